r"""Unequal radii in the atlas evaluator: the equal-pair atlas times a factor interpolated in Rj/Ri.

.. math::  k(\lambda, \beta, g, \nu_p, \nu_b, r) = k_1(\lambda, \beta, g, \nu_p, \nu_b)\; F(\lambda, \beta, g, \bar\nu, r),
           \qquad F = k(r) / k(1),

with :math:`r = R_j/R_i \ge 1` (sphere i the smaller: every normalisation, :math:`\lambda = R_b/R_i`,
:math:`g = L_c/R_i`, :math:`k/(E_i R_i^p)`, is the smaller sphere's), :math:`k_1` the dense equal-pair
evaluator (:class:`bondcontact.surrogate.evaluator.Atlas`) and :math:`F` interpolated from an atlas holding
several radius ratios (the packaged ``stiffness_atlas_unequal.nc``, ``config/atlas-unequal.yaml``): its
nodes' FE ratio :math:`k(r)/k(1)`, both from the same run, interpolated as :math:`\ln F` by a tensor spline
over :math:`(\xi(\lambda), \ln\beta, \ln g, \nu, \ln r)`, the evaluator's coordinates plus :math:`\ln r`.
:math:`F(1) = 1` exactly.  The factor is smooth and close to one (0.9-1.3 over the packaged grid), so a coarse
grid carries it; its error is measured on check points drawn in :math:`(1, r_{max})`, each with its twin at
:math:`r = 1` (:func:`bondcontact.studies.atlas.check_points`), by ``atlas_fit``.  A pair with
:math:`\nu_b \ne \nu_p` takes the factor at the mean Poisson ratio (the check points hold such pairs).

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
    open_dataset,
    tensor_spline,
    transform,
)

__all__ = ["RadiusFactor", "PACKAGED_UNEQUAL_ATLAS", "load_factor"]

#: the coarse atlas of Rj/Ri = 1, 2, 4 shipped with the package (``make atlas ATLAS_CONFIG=config/atlas-unequal.yaml``)
PACKAGED_UNEQUAL_ATLAS = Path(__file__).with_name("data") / "stiffness_atlas_unequal.nc"


class RadiusFactor:
    """:math:`F = k(R_j/R_i)/k(1)` of one load, interpolated from an atlas dataset with several radius ratios."""

    def __init__(self, dataset, load: str = "normal"):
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
        with np.errstate(invalid="ignore", divide="ignore"):
            y = np.log(k / k[..., one:one + 1])
        valid = np.isfinite(y)
        coords = [sub.bond_radius_ratio.values, sub.modulus_ratio.values, sub.gap_ratio.values, sub.poisson.values,
                  sub.radius_ratio.values]
        self.load, self.source, self.dataset = load, source, ds
        self.bounds = {name: (float(c.min()), float(c.max())) for name, c in
                       zip([a for a, _, _ in AXES] + ["radius_ratio"], coords)}
        self.nodes = (*transform(*coords[:4]), np.log(coords[4]))
        self.spline, _ = tensor_spline(self.nodes, fill_holes(np.where(valid, y, np.nan)))
        self.bad_cell = bad_cells(valid)
        errors = sub[f"{symbol}_estimated_rel_error"].transpose("bond_radius_ratio", "modulus_ratio", "gap_ratio",
                                                                "poisson_pair", "radius_ratio").values
        # only the nodes with a value (a ladder stopped at the dof budget keeps its estimate beside a NaN value);
        # NaN where the model gives no estimate of its own (the coupling, read from the shear solve)
        errors = np.where(np.isfinite(k), errors, np.nan)
        self.max_node_error = float(np.nanmax(errors)) if np.isfinite(errors).any() else math.nan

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

    def __call__(self, bond_radius_ratio, modulus_ratio, gap_ratio, poisson, radius_ratio) -> np.ndarray:
        """The factor k(Rj/Ri)/k(1) at the given points (they broadcast; ``poisson`` is the pair's mean)."""
        lam, mr, gap, nu, r = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in
                                                    (bond_radius_ratio, modulus_ratio, gap_ratio, poisson,
                                                     radius_ratio)))
        a = (lam, mr, gap, nu, r)
        self._check_domain(a)
        x = self._at(a)
        self._check_holes(x)
        return self._finish(self.spline(x), x, a)

    # the steps of __call__, shared with stacked.evaluate_many: a = the broadcast (lam, mr, gap, nu, r)
    def _check_domain(self, a) -> None:
        self.check_domain(bond_radius_ratio=a[0], modulus_ratio=a[1], gap_ratio=a[2], poisson=a[3], radius_ratio=a[4])

    def _at(self, a) -> np.ndarray:
        return self._points(*a)

    def _check_holes(self, x: np.ndarray, cells: tuple | None = None) -> None:
        hit = self._hole(x, cells)
        if np.any(hit):
            i = int(np.flatnonzero(hit)[0])
            values = [inverse_lam(x[i, 0]), math.exp(x[i, 1]), math.exp(x[i, 2]), x[i, 3], math.exp(x[i, 4])]
            point = ", ".join(f"{name} = {v:g}" for v, name in
                              zip(values, [a for a, _, _ in AXES] + ["radius_ratio"]))
            raise OutsideDomain(f"the unequal-radius atlas has no converged FE value at a corner of the cell holding "
                                f"({point}) ({self.source}); use method='fe'")

    def _finish(self, y: np.ndarray, x: np.ndarray, a, pair_values=None, shared=None) -> np.ndarray:
        return np.exp(y).reshape(a[0].shape)

    @property
    def _nodes(self):
        return self.nodes

    @property
    def _main_spline(self):
        return self.spline

    @property
    def _bad_cell(self):
        return self.bad_cell


_CACHE: dict[tuple[str, str], RadiusFactor] = {}


def load_factor(path: str | Path | None = None, load: str = "normal") -> RadiusFactor:
    """The :class:`RadiusFactor` of ``load`` in ``path`` (default: the packaged unequal-radius atlas), cached per
    process."""
    path = Path(path) if path is not None else PACKAGED_UNEQUAL_ATLAS
    key = (str(path.resolve()), load)
    if key not in _CACHE:
        if not path.exists():
            raise OutsideDomain(f"no unequal-radius atlas at {path}: build one with `make atlas "
                                "ATLAS_CONFIG=config/atlas-unequal.yaml` or use method='fe'")
        _CACHE[key] = RadiusFactor(path, load)
    return _CACHE[key]
