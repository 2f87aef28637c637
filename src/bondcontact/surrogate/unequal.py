r"""Unequal radii in the atlas evaluator: the equal-pair atlas times a factor interpolated in Rj/Ri.

.. math::  k(\lambda, \beta, g, \nu_p, \nu_b, r) = k_1(\lambda, \beta, g, \nu_p, \nu_b)\; F(\lambda, \beta, g, \bar\nu, r),
           \qquad F = k(r) / k(1),

with :math:`r = R_j/R_i \ge 1` (sphere i the smaller: every normalisation, :math:`\lambda = R_b/R_i`,
:math:`g = L_c/R_i`, :math:`k/(E_i R_i^p)`, is the smaller sphere's), :math:`k_1` the dense equal-pair
evaluator (:class:`bondcontact.surrogate.evaluator.Atlas`) and :math:`F` interpolated from an atlas holding
several radius ratios (the packaged ``stiffness_atlas_unequal.nc``, ``config/atlas-unequal.yaml``).

The factor is interpolated relative to a reference, the pair's two halves in series (:func:`series_references`):
each half of an equal pair is twice its stiffness, so the pair of a sphere of radius :math:`R_i` and one of
:math:`R_j` with the same bond is about the harmonic mean of the equal pair of :math:`R_i` and the equal pair
of :math:`R_j` (whose own ratios are :math:`\lambda/r` and :math:`g/r`),

.. math::  F_{ref} = \frac{2q}{1+q}, \qquad q = r^p\,\frac{\kappa(\lambda/r, \beta, g/r, \bar\nu)}
           {\kappa(\lambda, \beta, g, \bar\nu)},

with :math:`\kappa` the packaged equal-pair atlas of the load (outside its box, the value at the box's edge,
reached along the bond's ray :math:`(\lambda, g) \to s(\lambda, g)` where :math:`\lambda` is below it, times
the closed form's ratio: :func:`_equal_pairs`) and :math:`p` the load's power of the radius in its normalisation
(1 normal and shear, 3 torsion and bending).  The nodes' FE ratio :math:`k(r)/k(1)` (both from the same run) is
interpolated as :math:`\ln(F/F_{ref})` by a tensor spline over :math:`(\xi(\lambda), \ln\beta, \ln g, \nu, \ln r)`, the
evaluator's coordinates plus :math:`\ln r`.  The reference carries what a spline in :math:`\ln r` could not:
where a stiff bond reaches nearly to the smaller sphere's equator, the larger sphere's own ratio
:math:`\lambda/r` leaves the steep layer next to 1 within a few per cent of :math:`r = 1`, and :math:`F` falls
steeply there (to 0.35 at :math:`\lambda = 1`, :math:`r = 2`); relative to the series, the nodes' factor lies
within 0.97-1.02 (normal) and 0.96-1.10 (the lateral loads), against 0.35-1.47 and 0.50-1.86 alone.  On the
check points of two seeds that played no part in choosing it (40 each) the factor's largest error fell from
1.5-6.3 % to 0.14-0.88 % (docs/atlas.md, "The unequal-radius factor relative to two halves in series").  The
coupling (a moment about sphere i's centre, not a series quantity) has no reference (:math:`F_{ref} = 1`).
:math:`F(1) = 1` exactly.
Its error is measured on check points drawn in :math:`(1, r_{max})`, each with its twin at :math:`r = 1`
(:func:`bondcontact.studies.atlas.check_points`), by ``atlas_fit``.  A pair with :math:`\nu_b \ne \nu_p` takes
the spline at the mean Poisson ratio, the reference at its two, and the change the split makes to
:math:`\ln(F/F_{ref})` from an atlas holding such pairs at several radius ratios (:mod:`.unequal_pairs`: the atlas's
own where it has them, as the default grid does, else the packaged default-grid atlas, :func:`split_pairs_for`;
the check points hold such pairs).

For the coupling, the moment about sphere i's centre, swapping the spheres is not a symmetry: the moments
about the two centres sum to :math:`-d\,k_s` (:mod:`bondcontact.fem.fourier_pair`), which
:func:`bondcontact.surrogate.api.stiffness` uses when the larger sphere is given first.

Outside the factor's box (or in a cell touching a node whose ladder did not converge) it refuses, naming the
parameter, its value and the domain.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .evaluator import (
    AXES,
    SYMBOL,
    OutsideDomain,
    bad_cells,
    clipped_points,
    fill_holes,
    in_bad_cell,
    inverse_lam,
    load_atlas,
    open_dataset,
    tensor_spline,
    transform,
)

__all__ = ["RadiusFactor", "PACKAGED_UNEQUAL_ATLAS", "PACKAGED_SPLIT_PAIRS", "load_factor", "series_references",
           "split_pairs_for", "REFERENCES"]

#: the coarse atlas of Rj/Ri = 1, 1.414, 2, 2.828, 4 shipped with the package
#: (``make atlas ATLAS_CONFIG=config/atlas-unequal.yaml``)
PACKAGED_UNEQUAL_ATLAS = Path(__file__).with_name("data") / "stiffness_atlas_unequal.nc"
#: the default grid's atlas (``make atlas``: Rj/Ri 1, 2, 4 and its four pairs with nu_b != nu_p), shipped for the
#: change of the packaged factor with nu_b != nu_p, which the packaged unequal atlas does not hold
#: (:class:`~.unequal_pairs.SplitCorrection`)
PACKAGED_SPLIT_PAIRS = Path(__file__).with_name("data") / "stiffness_atlas_default.nc"


#: the power p of the radius in each load's normalisation k/(E R^p); the coupling has no reference
POWER = {"normal": 1, "torsion": 3, "bending": 3, "shear": 1}
#: the factor's references: the pair's two halves in series (the default), or none (F interpolated alone)
REFERENCES = ("series", None)


#: the equal-pair atlases' axes a point is clipped along (the larger sphere's lam/r and g/r leave the box)
_CLIPPED = ("bond_radius_ratio", "modulus_ratio", "gap_ratio")


def _equal_pairs(loads, lam, mr, gap, nu, nub) -> dict:
    """{load: the packaged equal-pair atlas of the load at (lam, mr, gap, nu, nub)}, the loads on one grid
    stacked (:func:`~.stacked.evaluate_many`); outside the atlas's box the value at a point of the box times the
    ratio of the load's closed form (the atlas's reference) at the point and there.

    That point: a bond smaller than the box's smallest Rb/Rp is moved along its ray, (lam, g) -> s (lam, g) with
    s = lam_min / lam, to the box's edge (a bond much smaller than the sphere sees nearly a half-space, whose
    k/(E R^p) goes as s^p at a fixed Lc/Rb; the closed form's ratio carries that and the sphere's curvature), then
    every ratio still outside to the box's nearest point.  (Until 2026-12-18 every ratio went to the nearest
    point, lam alone to lam_min at a fixed g: the larger sphere's F_ref was then 1.4-3.8 % off its FE halves at
    Rb/Rj 0.009, and the error swung with the gap; along the ray within 0.1 %; docs/atlas.md, "The series
    reference continued along the bond's ray".)"""
    from .stacked import evaluate_many

    atlases = {load: load_atlas(None, load) for load in loads}
    boxes: dict = {}
    for load, atlas in atlases.items():  # one group per box (the packaged atlases share theirs)
        boxes.setdefault(tuple(atlas.bounds[n] for n in _CLIPPED), []).append(load)
    values, result = (lam, mr, gap), {}
    for box, group in boxes.items():
        s = np.maximum(box[0][0] / np.asarray(lam, dtype=float), 1.0)  # 1 but for a bond below the box
        inside = tuple(np.clip(v, *b) for v, b in zip((lam * s, mr, gap * s), box))
        k = evaluate_many({load: atlases[load] for load in group}, (*inside, nu, nub))
        moved = np.flatnonzero(np.ravel(np.any([c != v for c, v in zip(inside, values)], axis=0)))
        at = [np.ravel(v)[moved] for v in (*values, nu, nub)]
        edge = [np.ravel(v)[moved] for v in (*inside, nu, nub)]
        for load in group:
            if isinstance(k[load], Exception):
                raise k[load]
            v = np.array(k[load], dtype=float)  # a copy of its own, changed in place below
            if moved.size:
                ref = atlases[load].reference
                v.reshape(-1)[moved] *= ref(*at) / ref(*edge)
            result[load] = v
    return result


def series_references(loads, lam, mr, gap, nu, r, nub=None, own: dict | None = None) -> dict:
    r"""{load: :math:`F_{ref} = 2q/(1+q)`}, :math:`q = r^p\,\kappa(\lambda/r, \beta, g/r)/\kappa(\lambda, \beta, g)`,
    the factor of the pair's two halves in series, each half an equal pair's (the module's docstring), with
    :math:`\kappa` the packaged equal-pair atlas at the Poisson ratios (``nu``, ``nub``; ``nub`` default ``nu``);
    1 for the coupling.  ``own``: {load: :math:`\kappa(\lambda, \beta, g)`} where already known (the equal pair's
    value :func:`bondcontact.stiffness` multiplies)."""
    nub = nu if nub is None else nub
    lam, mr, gap, nu, nub, r = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (lam, mr, gap, nu, nub, r)))
    out = {load: np.ones(lam.shape) for load in loads if load not in POWER}
    series = [load for load in loads if load in POWER]
    if not series:
        return out
    own = dict(own or {})
    missing = [load for load in series if load not in own]
    if missing:
        own.update(_equal_pairs(missing, lam, mr, gap, nu, nub))
    other = _equal_pairs(series, lam / r, mr, gap / r, nu, nub)
    for load in series:
        q = r ** POWER[load] * other[load] / own[load]
        out[load] = 2.0 * q / (1.0 + q)
    return out


class RadiusFactor:
    """:math:`F = k(R_j/R_i)/k(1)` of one load, interpolated from an atlas dataset with several radius ratios,
    relative to ``reference`` (:data:`REFERENCES`: ``"series"``, :func:`series_references`, or None).

    Called as ``(lam, mr, gap, nu, r)``, or ``(lam, mr, gap, nu_p, r, nu_b)``: the spline at the mean Poisson
    ratio, the reference at the pair's own two."""

    def __init__(self, dataset, load: str = "normal", reference: str | None = "series", pairs="auto"):
        r"""``pairs``: an atlas holding pairs with :math:`\nu_b \ne \nu_p` at several radius ratios, from which
        their change of the factor is taken (:class:`~.unequal_pairs.SplitCorrection`); ``"auto"``:
        :func:`split_pairs_for`; None: no change (the spline at the mean and the reference at the two alone)."""
        if reference not in REFERENCES:
            raise ValueError(f"reference = {reference!r}: one of {REFERENCES}")
        ds, source = open_dataset(dataset)
        symbol = SYMBOL[load]
        ratios = np.sort(ds.radius_ratio.values)
        if symbol not in ds or 1.0 not in ratios or len(ratios) < 2:
            raise OutsideDomain(f"the atlas ({source}) holds no {load} stiffness ({symbol}) at Rj/Ri = 1 and another "
                                f"ratio (it has {ds.attrs.get('loads_computed', '?')} at Rj/Ri = {ratios.tolist()}); "
                                "use method='fe'")
        equal = np.flatnonzero(ds.poisson.values == ds.poisson_bond.values)
        sub = ds.isel(poisson_pair=equal).sortby("radius_ratio")
        sub = sub.isel(poisson_pair=np.argsort(sub.poisson.values))
        k = sub[symbol].transpose("bond_radius_ratio", "modulus_ratio", "gap_ratio", "poisson_pair",
                                  "radius_ratio").values
        one = int(np.flatnonzero(sub.radius_ratio.values == 1.0)[0])
        coords = [sub.bond_radius_ratio.values, sub.modulus_ratio.values, sub.gap_ratio.values, sub.poisson.values,
                  sub.radius_ratio.values]
        self.load, self.source, self.dataset, self.reference = load, source, ds, reference
        with np.errstate(invalid="ignore", divide="ignore"):
            g = np.meshgrid(*coords, indexing="ij")
            y = np.log(k / k[..., one:one + 1] / self._reference((g[0], g[1], g[2], g[3], g[4])))
        valid = np.isfinite(y)
        self.bounds = {name: (float(c.min()), float(c.max())) for name, c in
                       zip([a for a, _, _ in AXES] + ["radius_ratio"], coords)}
        self.nodes = (*transform(*coords[:4]), np.log(coords[4]))
        # ln(F/F_ref) is 0 at r = 1 (F = F_ref = 1 there): interpolated as ln r times a spline Z of y/ln r over the
        # other radius nodes, one degree lower in ln r. With three radius nodes that is the same quadratic in ln r
        # the plain interpolant of y is (the one with y(1) = 0 through the other two), on 2 instead of 3 B-spline
        # terms along ln r: a third fewer terms per point to evaluate, scipy's cost
        y = fill_holes(np.where(valid, y, np.nan))
        rho = self.nodes[4][self.nodes[4] > 0]
        if len(rho) != len(self.nodes[4]) - 1 or one != 0:
            raise ValueError(f"the atlas ({source}) has Rj/Ri = {coords[4].tolist()}: 1 must be its smallest")
        self.spline, _ = tensor_spline((*self.nodes[:4], rho), y[..., 1:] / rho,
                                       max_degree=3)
        self.bad_cell = bad_cells(valid)
        errors = sub[f"{symbol}_estimated_rel_error"].transpose("bond_radius_ratio", "modulus_ratio", "gap_ratio",
                                                                "poisson_pair", "radius_ratio").values
        # only the nodes with a value (a ladder stopped at the dof budget keeps its estimate beside a NaN value);
        # NaN where the model gives no estimate of its own (the coupling, read from the shear solve)
        errors = np.where(np.isfinite(k), errors, np.nan)
        self.max_node_error = float(np.nanmax(errors)) if np.isfinite(errors).any() else math.nan
        self._pairs_source = split_pairs_for(ds) if isinstance(pairs, str) and pairs == "auto" else pairs
        self._split = False if self._pairs_source is not None else None  # built on first use

    def split_correction(self):
        r"""The :class:`~.unequal_pairs.SplitCorrection` of the pairs with :math:`\nu_b \ne \nu_p` (None where
        their atlas cannot determine it), built on first use: a call on equal ratios alone never pays for it."""
        if self._split is False:
            from .unequal_pairs import SplitCorrection

            split = SplitCorrection(self._pairs_source, SYMBOL[self.load],
                                    lambda lam, mr, gap, nu, r, nub: self._reference((lam, mr, gap, nu, r, nub)))
            self._split = split if split.splines is not None else None
        return self._split

    def check_domain(self, **values) -> None:
        """Raise :class:`OutsideDomain` for the first value outside its axis's [min, max]."""
        names = {"radius_ratio": ("Rj/Ri", "the larger sphere's radius over the smaller's, from radius_i and radius_j")}
        names.update({a: (option, long) for a, option, long in AXES})
        for name, (option, long_name) in names.items():
            x = np.asarray(values[name], dtype=float)
            lo, hi = self.bounds[name]
            out = ~((x >= lo * (1 - 1e-12)) & (x <= hi * (1 + 1e-12)))
            if np.any(out):
                bad = float(np.ravel(x)[np.ravel(out)][0])
                raise OutsideDomain(f"{option} = {bad:g} ({long_name}) is outside the unequal-radius atlas domain "
                                    f"[{lo:g}, {hi:g}] ({self.source}); use method='fe'")

    def _points(self, lam, mr, gap, nu, r) -> np.ndarray:
        return clipped_points((*transform(lam, mr, gap, nu), np.log(r)), self.nodes)

    def _hole(self, x: np.ndarray, cells: tuple | None = None) -> np.ndarray:
        return in_bad_cell(x, self.bad_cell, self.nodes, cells)

    def covers(self, bond_radius_ratio, modulus_ratio, gap_ratio, poisson, radius_ratio) -> np.ndarray:
        """True where :meth:`__call__` answers: inside the box and in a cell with every corner converged."""
        arrays = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in
                                       (bond_radius_ratio, modulus_ratio, gap_ratio, poisson, radius_ratio)))
        ok = np.ones(arrays[0].shape, dtype=bool)
        for name, v in zip([a for a, _, _ in AXES] + ["radius_ratio"], arrays):
            lo, hi = self.bounds[name]
            ok &= (v >= lo * (1 - 1e-12)) & (v <= hi * (1 + 1e-12))
        return ok & ~self._hole(self._points(*arrays)).reshape(ok.shape)

    def __call__(self, bond_radius_ratio, modulus_ratio, gap_ratio, poisson, radius_ratio,
                 poisson_bond=None) -> np.ndarray:
        """The factor k(Rj/Ri)/k(1) at the given points (they broadcast): the spline at the pair's mean Poisson
        ratio, the reference at ``poisson`` and ``poisson_bond`` (default: ``poisson``, then the mean itself)."""
        a = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in
                                  (bond_radius_ratio, modulus_ratio, gap_ratio, poisson, radius_ratio,
                                   poisson if poisson_bond is None else poisson_bond)))
        self._check_domain(a)
        x = self._at(a)
        self._check_holes(x)
        return self._finish(self.spline(x), x, a)

    # the steps of __call__, shared with stacked.evaluate_many: a = the broadcast (lam, mr, gap, nu, r) or
    # (lam, mr, gap, nu_p, r, nu_b), the spline at the mean Poisson ratio
    @staticmethod
    def _mean_poisson(a):
        return a[3] if len(a) < 6 else 0.5 * (a[3] + a[5])

    def _check_domain(self, a) -> None:
        self.check_domain(bond_radius_ratio=a[0], modulus_ratio=a[1], gap_ratio=a[2], poisson=self._mean_poisson(a),
                          radius_ratio=a[4])

    def _at(self, a) -> np.ndarray:
        return self._points(a[0], a[1], a[2], self._mean_poisson(a), a[4])

    def _check_holes(self, x: np.ndarray, cells: tuple | None = None) -> None:
        hit = self._hole(x, cells)
        if np.any(hit):
            i = int(np.flatnonzero(hit)[0])
            values = [inverse_lam(x[i, 0]), math.exp(x[i, 1]), math.exp(x[i, 2]), x[i, 3], math.exp(x[i, 4])]
            point = ", ".join(f"{name} = {v:g}" for v, name in
                              zip(values, [a for a, _, _ in AXES] + ["radius_ratio"]))
            raise OutsideDomain(f"the unequal-radius atlas has no converged FE value at a corner of the cell holding "
                                f"({point}) ({self.source}); use method='fe'")

    def _reference(self, a, shared=None) -> np.ndarray:
        """The reference at ``a`` (as :meth:`_finish` takes it); ``shared``: {load: reference} computed for
        several factors at once (:func:`series_references`, as :func:`bondcontact.stiffness` does)."""
        if self.reference is None:
            return np.ones(np.broadcast(a[0], a[4]).shape)
        if isinstance(shared, dict) and self.load in shared:
            return shared[self.load]
        nub = a[5] if len(a) > 5 else None
        return series_references((self.load,), a[0], a[1], a[2], a[3], a[4], nub)[self.load]

    def _finish(self, y: np.ndarray, x: np.ndarray, a, pair_values=None, shared=None) -> np.ndarray:
        r"""The factor from the spline Z's values ``y`` at the clipped points ``x``: exp(ln r Z) F_ref, times the
        split's change (:meth:`split_correction`) where :math:`\nu_b \ne \nu_p`."""
        z = x[:, 4] * y
        if len(a) > 5:
            d = np.ravel(a[5] - a[3])
            k = np.flatnonzero(d != 0)  # only the pairs with nu_b != nu_p pay for it
            if k.size and (split := self.split_correction()) is not None:
                z[k] += split(x[k][:, [0, 1, 2, 4]], d[k], np.ravel(0.5 * (a[3] + a[5]))[k])
        return np.exp(z).reshape(a[0].shape) * self._reference(a, shared)

    @property
    def _nodes(self):
        return self.nodes

    @property
    def _main_spline(self):
        return self.spline

    @property
    def _bad_cell(self):
        return self.bad_cell


_CACHE: dict[tuple, RadiusFactor] = {}


def split_pairs_for(ds):
    """The atlas the factor of the atlas dataset ``ds`` takes its change with nu_b != nu_p from: ``ds`` itself where
    it holds such pairs at several radius ratios, else the packaged default-grid atlas (:data:`PACKAGED_SPLIT_PAIRS`;
    None if absent), as the factor's reference takes the packaged equal-pair atlases."""
    if bool(np.any(ds.poisson.values != ds.poisson_bond.values)) and ds.sizes.get("radius_ratio", 1) > 1:
        return ds
    return PACKAGED_SPLIT_PAIRS if PACKAGED_SPLIT_PAIRS.exists() else None


def load_factor(path: str | Path | None = None, load: str = "normal", reference: str | None = "series") -> RadiusFactor:
    """The :class:`RadiusFactor` of ``load`` in ``path`` (default: the packaged unequal-radius atlas), with its
    change for nu_b != nu_p from :func:`split_pairs_for`, cached per process."""
    path = Path(path) if path is not None else PACKAGED_UNEQUAL_ATLAS
    key = (str(path.resolve()), load, reference)
    if key not in _CACHE:
        if not path.exists():
            raise OutsideDomain(f"no unequal-radius atlas at {path}: build one with `make atlas "
                                "ATLAS_CONFIG=config/atlas-unequal.yaml` or use method='fe'")
        _CACHE[key] = RadiusFactor(path, load, reference)
    return _CACHE[key]
