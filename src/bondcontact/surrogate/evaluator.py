r"""The atlas evaluator: a tensor-product spline through the FE atlas, in transformed coordinates.

Coordinates are :math:`(\xi(\lambda), \ln(E_p/E_b), \ln(L_c/R_i), \nu)` with
:math:`\xi = \ln\lambda - (1-\lambda)^{1/4}` (logarithmic for small bonds; near :math:`\lambda = 1`, where a
stiff bond reaching the equator stiffens like :math:`(1-\lambda)^{0.28}`, it straightens that rise), the
Poisson axis being the atlas's equal pairs (:math:`\nu_b = \nu_p`).  The interpolated value is not the
stiffness itself but its log-ratio to a reference, the load's fitted closed form
(:func:`bondcontact.surrogate.closed_form.kn`, the parameter-free :func:`~.closed_form.skeleton` if no
constants are given or packaged; :func:`bondcontact.surrogate.closed_form_lateral.evaluate` for torsion,
bending and shear, and the statics' -(1 + g/2) times the shear's for the coupling),

.. math::  y = \ln\bigl(k_{FE} / k_{ref}\bigr),

which carries the rigid-punch, layer and cylinder asymptotes, so the spline only has to follow a smooth
residual of a few per cent (the stiffness itself spans six decades over the atlas).  Degree 3 on axes with
at least four nodes, less on shorter ones; the spline interpolates, so it returns the FE values at the nodes
(to round-off).  The normal load's reference changes slope at Ep = Eb (its soft- and stiff-bond terms), so its
residual does too: there the spline is only continuous, the two sides of the node cubic splines of their own.  For :math:`\nu_b \ne \nu_p` the reference is evaluated with both and the residual is the
equal-pair spline's at the pair's mean Poisson ratio plus a change with :math:`\Delta = \nu_b - \nu_p`
(:meth:`Atlas._pair_correction`: three terms per node, fitted on the atlas's unequal pairs and interpolated
like the residual); its error is measured on the check points and, each unequal pair left out in turn, on
the atlas's unequal pairs (``atlas_evaluator`` table).

Outside the grid's box the evaluator refuses (:class:`OutsideDomain`, naming the parameter, its value and
the domain); a node whose FE ladder did not converge leaves a hole: queries in a cell touching it refuse too.

:func:`bondcontact.surrogate.stacked.evaluate_many` gives several loads at the same points as their own calls
do, the loads on one grid sharing the work (:func:`bondcontact.stiffness` uses it for every load at once).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..case import ParameterError
from .closed_form import skeleton
from .coordinates import inverse_lam, transform

__all__ = ["OutsideDomain", "Atlas", "load_atlas", "PACKAGED_ATLAS", "PACKAGED_LATERAL_ATLAS", "packaged_atlas"]

#: the atlas shipped with the package (a copy of a ``make atlas`` run's dataset; its attributes say which):
#: the normal load (``make atlas ATLAS_CONFIG=config/atlas-normal.yaml``: the default grid's equal radii)
PACKAGED_ATLAS = Path(__file__).with_name("data") / "stiffness_atlas.nc"
#: torsion, bending, shear and the coupling, on their own grid (``config/atlas-lateral.yaml``)
PACKAGED_LATERAL_ATLAS = Path(__file__).with_name("data") / "stiffness_atlas_lateral.nc"


def packaged_atlas(load: str) -> Path:
    """The shipped atlas that holds ``load``."""
    return PACKAGED_ATLAS if load == "normal" else PACKAGED_LATERAL_ATLAS

#: variable of each load in the atlas
SYMBOL = {"normal": "kn", "torsion": "kt", "bending": "kb", "shear": "ks", "coupling": "ksb"}

#: The loads whose spline is only continuous at Ep = Eb: their reference switches there between its soft- and
#: stiff-bond terms and its slope in ln(Ep/Eb) jumps, so the residual's does too.  The normal load's
#: (``closed_form.Terms.soft``, ``.stiff``: a jump of 0.03 at the median); the torsion's and bending's rims,
#: ``(1/beta - 1)_+`` to the power 1 in their references (``closed_form_lateral.REFERENCE_RIM_POWER_FLOOR``; the
#: closed forms' own powers 0.68 and 0.65 cusp them): a jump of about 1e-3 at Rb/Rp 0.82, 0.01-0.02 at 0.98,
#: 0.03-0.06 at 1.  The shear's rim power is above 1 (no jump), and the coupling is the shear's.  Measured
#: (2026-12-18, the packaged lateral atlas with the power-1 references, max % against FE points off the grid,
#: with the break -> without): torsion 0.17 -> 0.20 on the 100 check points, 0.19 -> 0.40, 0.53 -> 0.47 and
#: 0.34 -> 0.47 on three samples of 30 in Rb/Rp 0.98-1 (seeds 18, 19, 21); bending 0.63 -> 1.18, 0.13 -> 0.19,
#: 0.35 -> 0.36, 0.58 -> 0.57 (``benchmarks/study_fresh_points.py --kinked``; docs/atlas.md).
#: ``tests/test_surrogate_lateral.py`` checks which references are kinked.
KINKED_AT_EQUAL_MODULI = ("normal", "torsion", "bending")

#: evaluator axis -> (atlas coordinate, option name, long name)
AXES = (
    ("bond_radius_ratio", "bond_radius_ratio", "Rb/min(Ri, Rj)"),
    ("modulus_ratio", "modulus_ratio", "Ei/Eb"),
    ("gap_ratio", "gap_ratio", "Lc/Ri"),
    ("poisson", "poisson", "nu_i (particles)"),
)


#: the terms of the residual's change with nu_b - nu_p at fixed mean (:meth:`Atlas._pair_correction`):
#: Delta, Delta^2 and Delta (mean - 0.25), fitted on the atlas's pairs with nu_b != nu_p (the default grid's
#: four: Delta = +-0.1 at mean 0.25, +0.15 at 0.325, -0.15 at 0.175)
NPAIRTERMS = 3


def pair_terms(d: np.ndarray, design: np.ndarray) -> np.ndarray:
    r"""The :data:`NPAIRTERMS` terms at each node, ``(..., NPAIRTERMS)``, fitted by least squares to the changes ``d``
    (``(..., pair)``) of the pairs with :math:`\nu_b \ne \nu_p` whose rows of ``design`` (``(pair, NPAIRTERMS)``)
    are the terms' values; each node on the pairs it has a finite value for, NaN where those do not determine the
    terms (to be filled by :func:`fill_holes`)."""
    coef = np.full((*d.shape[:-1], NPAIRTERMS), np.nan)
    ok = np.isfinite(d)
    for pattern in {tuple(row) for row in ok.reshape(-1, d.shape[-1])}:
        use = np.array(pattern)
        if np.linalg.matrix_rank(design[use]) < NPAIRTERMS:
            continue
        where = (ok == use).all(axis=-1)
        coef[where] = d[where][:, use] @ np.linalg.pinv(design[use]).T
    return coef


class OutsideDomain(ParameterError):
    """A query outside the atlas's domain (or in a cell whose FE values are missing)."""


@dataclass
class _Spline:
    spline: object
    nodes: tuple[np.ndarray, ...]  # transformed node coordinates per axis
    bad_cell: np.ndarray  # bool, one per cell: some corner has no converged FE value
    source: str
    info: dict


def fill_holes(y: np.ndarray) -> np.ndarray:
    """NaN nodes replaced by the mean of their valid neighbours (repeated until none is left).

    Only so that the spline can be built: the cells around a hole refuse queries.
    """
    y = y.copy()
    for _ in range(sum(y.shape)):
        holes = np.isnan(y)
        if not holes.any():
            return y
        total = np.zeros_like(y)
        count = np.zeros_like(y)
        for axis in range(y.ndim):
            for shift in (1, -1):
                neighbour = np.roll(y, shift, axis=axis)
                edge = [slice(None)] * y.ndim
                edge[axis] = 0 if shift == 1 else -1
                neighbour[tuple(edge)] = np.nan
                ok = ~np.isnan(neighbour)
                total[ok] += neighbour[ok]
                count[ok] += 1
        fill = holes & (count > 0)
        y[fill] = total[fill] / count[fill]
    if np.isnan(y).any():
        raise ValueError("the atlas has no converged value to interpolate from")
    return y


def _knots_with_break(x: np.ndarray, b: int) -> np.ndarray:
    """Cubic knots through nodes ``x`` that join two not-a-knot splines, ``x[:b+1]`` and ``x[b:]``, at node ``b``
    with a triple knot: continuous there, its derivatives free to jump (``len(x) + 4`` knots)."""
    return np.concatenate([[x[0]] * 4, x[2:b - 1], [x[b]] * 3, x[b + 2:len(x) - 2], [x[-1]] * 4])


def tensor_spline(nodes, values: np.ndarray, max_degree: int = 3, breaks: dict | None = None):
    """``(spline, degrees)``: the tensor-product B-spline interpolating ``values`` (one axis per node array) at
    ``nodes``, of degree ``min(max_degree, nodes - 1)`` per axis; an axis of one node is constant (degree 1
    through two copies of it, a unit either side).  ``breaks`` ({axis: node index}): a cubic axis is only
    continuous at that node, the two sides splines of their own (if each has at least four nodes)."""
    from scipy.interpolate import make_interp_spline

    from .bspline import TensorSpline

    c, knots, degrees = values, [], []
    for axis, x in enumerate(nodes):
        deg = min(max_degree, len(x) - 1)
        if deg == 0:  # a single node: constant along this axis
            x = np.array([x[0] - 1.0, x[0] + 1.0])
            c = np.concatenate([c, c], axis=axis)
            deg = 1
        b = (breaks or {}).get(axis)
        t = _knots_with_break(x, b) if b is not None and deg == 3 and b >= 3 and len(x) - b >= 4 else None
        spl = make_interp_spline(x, c, k=deg, t=t, axis=axis)
        c = np.moveaxis(spl.c, 0, axis)
        knots.append(spl.t)
        degrees.append(deg)
    return TensorSpline(tuple(knots), c, tuple(degrees)), tuple(degrees)


def open_dataset(dataset) -> tuple:
    """``(dataset, source)``: an atlas given as a path (loaded into memory) or as an in-memory dataset."""
    import xarray as xr

    if not isinstance(dataset, (str, Path)):
        return dataset, "in-memory dataset"
    with xr.open_dataset(dataset) as ds:
        return ds.load(), str(dataset)


def clipped_points(coordinates, nodes) -> np.ndarray:
    """``(n, d)`` points of the transformed ``coordinates`` (d arrays), each clipped to its axis's nodes' range
    (round-off outside the box)."""
    x = np.stack([np.ravel(a) for a in coordinates], axis=-1)
    for axis, n in enumerate(nodes):
        x[:, axis] = np.clip(x[:, axis], n[0], n[-1])
    return x


def cell_index(x: np.ndarray, nodes) -> tuple:
    """Per axis, the index of the cell of ``nodes`` holding each point of ``x`` (:func:`clipped_points`)."""
    return tuple(np.clip(np.searchsorted(n, x[:, a], side="right") - 1, 0, max(len(n) - 2, 0))
                 for a, n in enumerate(nodes))


def in_bad_cell(x: np.ndarray, bad_cell: np.ndarray, nodes, cells: tuple | None = None) -> np.ndarray:
    """Per point of ``x`` (:func:`clipped_points`), whether its cell is one of ``bad_cell``'s (:func:`bad_cells`);
    ``cells``: :func:`cell_index` of ``x`` if known."""
    if not bad_cell.any():
        return np.zeros(len(x), dtype=bool)
    return bad_cell[cell_index(x, nodes) if cells is None else cells]


def bad_cells(valid: np.ndarray) -> np.ndarray:
    """A cell is bad if any of its 2^d corners is not valid."""
    bad = ~valid
    for axis in range(valid.ndim):
        n = bad.shape[axis]
        if n == 1:
            continue
        lo = np.take(bad, range(n - 1), axis=axis)
        hi = np.take(bad, range(1, n), axis=axis)
        bad = lo | hi
    return bad


class Atlas:
    """Evaluate one load of an atlas dataset (``results/datasets/stiffness_atlas.nc`` or the packaged copy)."""

    def __init__(self, dataset, load: str = "normal", params=None):
        ds, source = open_dataset(dataset)
        symbol = SYMBOL[load]
        if symbol not in ds:
            raise OutsideDomain(f"the atlas ({source}) has no {load} stiffness ({symbol}); it holds "
                                f"{ds.attrs.get('loads_computed', '?')}; use method='fe'")
        self.load, self.dataset, self.source = load, ds, source
        equal = np.flatnonzero(ds.poisson.values == ds.poisson_bond.values)
        if len(equal) == 0:
            raise ValueError(f"the atlas ({source}) has no pair with nu_b = nu_p to interpolate along")
        sub = ds.isel(poisson_pair=equal, radius_ratio=[int(np.flatnonzero(ds.radius_ratio.values == 1.0)[0])])
        sub = sub.sortby("poisson_pair")
        order = np.argsort(sub.poisson.values)
        sub = sub.isel(poisson_pair=order)
        k = sub[symbol].isel(radius_ratio=0).transpose("bond_radius_ratio", "modulus_ratio", "gap_ratio",
                                                       "poisson_pair").values
        coords = [sub.bond_radius_ratio.values, sub.modulus_ratio.values, sub.gap_ratio.values, sub.poisson.values]
        self.bounds = {name: (float(c.min()), float(c.max())) for (name, _, _), c in zip(AXES, coords)}
        self.reference, self.reference_name = _reference(params, load)
        grids = np.meshgrid(*coords, indexing="ij")
        y = np.log(k / self.reference(grids[0], grids[1], grids[2], grids[3], grids[3]))
        valid = np.isfinite(y)
        y = fill_holes(np.where(valid, y, np.nan))
        nodes = transform(*coords)
        # the reference's slope in Ep/Eb jumps at Ep = Eb (KINKED_AT_EQUAL_MODULI), and so does the residual:
        # the spline is only continuous at that node
        self._breaks = ({1: int(np.flatnonzero(coords[1] == 1.0)[0])}
                        if load in KINKED_AT_EQUAL_MODULI and 1.0 in coords[1] else {})
        spline, _ = tensor_spline(nodes, y, breaks=self._breaks)
        self._spline = _Spline(spline, nodes, bad_cells(valid), source, dict(ds.attrs))
        self._pairs = self._pair_correction(ds, symbol, coords, nodes)
        self.rtol = float(ds.attrs.get("rtol", math.nan))
        node_errors = sub[f"{symbol}_estimated_rel_error"].isel(radius_ratio=0).transpose(
            "bond_radius_ratio", "modulus_ratio", "gap_ratio", "poisson_pair").values
        # only the nodes the spline stands on: a ladder stopped at the dof budget keeps its estimate beside a NaN
        # value; NaN where the model gives no estimate of its own (the coupling, read from the shear solve)
        node_errors = np.where(valid, node_errors, np.nan)
        self.max_node_error = float(np.nanmax(node_errors)) if np.isfinite(node_errors).any() else math.nan

    # ------------------------------------------------------------------
    def check_domain(self, **values) -> None:
        """Raise :class:`OutsideDomain` for the first value outside its axis's [min, max]."""
        for (name, option, long_name) in AXES:
            x = np.asarray(values[name], dtype=float)
            lo, hi = self.bounds[name]
            out = ~((x >= lo * (1 - 1e-12)) & (x <= hi * (1 + 1e-12)))
            if np.any(out):
                bad = float(np.ravel(x)[np.ravel(out)][0])
                raise OutsideDomain(f"{option} = {bad:g} ({long_name}) is outside the atlas domain "
                                    f"[{lo:g}, {hi:g}] ({self.source}); use method='fe'")
        nub = np.asarray(values["poisson_bond"], dtype=float)
        lo, hi = self.bounds["poisson"]
        out = ~((nub >= lo - 1e-12) & (nub <= hi + 1e-12))
        if np.any(out):
            bad = float(np.ravel(nub)[np.ravel(out)][0])
            raise OutsideDomain(f"bond_poisson = {bad:g} (nu_b) is outside the atlas domain [{lo:g}, {hi:g}] "
                                f"({self.source}); use method='fe'")

    def __call__(self, bond_radius_ratio, modulus_ratio, gap_ratio, poisson, poisson_bond=None) -> np.ndarray:
        """Normalised stiffness k/(Ei Ri) at the given points (they broadcast); refuses outside the domain."""
        poisson_bond = poisson if poisson_bond is None else poisson_bond
        lam, mr, gap, nu, nub = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in
                                                      (bond_radius_ratio, modulus_ratio, gap_ratio, poisson,
                                                       poisson_bond)))
        a = (lam, mr, gap, nu, nub)
        self._check_domain(a)
        x = self._at(a)
        self._check_holes(x)
        return self._finish(self._spline.spline(x), x, a)

    # the steps of __call__, shared with stacked.evaluate_many: a = the broadcast (lam, mr, gap, nu, nub)
    def _check_domain(self, a) -> None:
        self.check_domain(bond_radius_ratio=a[0], modulus_ratio=a[1], gap_ratio=a[2], poisson=a[3], poisson_bond=a[4])

    def _at(self, a) -> np.ndarray:
        return self._points(a[0], a[1], a[2], 0.5 * (a[3] + a[4]))

    def _finish(self, y: np.ndarray, x: np.ndarray, a, pair_values=None, shared=None) -> np.ndarray:
        """The stiffness from the residual spline's values ``y`` at ``x`` (changed in place); ``pair_values(xk)``:
        the three pair-correction splines' values at ``xk`` (default: evaluated here); ``shared``: ``(t, memo)``,
        a :class:`~.closed_form.Terms` of ``a`` for the reference (:meth:`_ClosedForm.on`)."""
        lam, mr, gap, nu, nub = a
        d = np.ravel(nub - nu)
        k = np.flatnonzero(d != 0)  # the nu_b - nu_p terms vanish where the pair is equal: only the others pay for them
        if self._pairs is not None and k.size:
            d = d[k]
            m = np.ravel(0.5 * (nu + nub))[k] - 0.25
            p = (spl(x[k, :3]) for spl in self._pairs) if pair_values is None else pair_values(x[k, :3])
            y[k] = y[k] + sum(v * t for v, t in zip(p, (d, d**2, d * m)))
        on = getattr(self.reference, "on", None)
        ref = self.reference(lam, mr, gap, nu, nub) if shared is None or on is None else on(*shared)
        return np.exp(y.reshape(lam.shape)) * ref

    def _pair_correction(self, ds, symbol: str, coords, nodes):
        r"""Splines ``(A, B, C)`` over the first three axes of the residual's change with
        :math:`\Delta = \nu_b - \nu_p` at the mean :math:`\bar\nu`,
        :math:`y(\nu_p, \nu_b) = y(\bar\nu, \bar\nu) + A\,\Delta + B\,\Delta^2 + C\,\Delta(\bar\nu - 1/4)`,
        fitted at each node by least squares on the atlas's pairs with :math:`\nu_b \ne \nu_p` (None unless
        they determine the three terms).  A node whose unequal pairs did not converge takes its neighbours'
        values."""
        unequal = np.flatnonzero(ds.poisson.values != ds.poisson_bond.values)
        delta = ds.poisson_bond.values[unequal] - ds.poisson.values[unequal]
        mean = 0.5 * (ds.poisson_bond.values[unequal] + ds.poisson.values[unequal])
        design = np.stack([delta, delta**2, delta * (mean - 0.25)], axis=-1)
        if len(unequal) == 0 or np.linalg.matrix_rank(design) < NPAIRTERMS:
            return None
        rr = int(np.flatnonzero(ds.radius_ratio.values == 1.0)[0])
        grids = np.meshgrid(*coords[:3], indexing="ij")
        d = []
        for q in unequal:
            nu, nub = float(ds.poisson.values[q]), float(ds.poisson_bond.values[q])
            k = ds[symbol].isel(radius_ratio=rr, poisson_pair=q).transpose(
                "bond_radius_ratio", "modulus_ratio", "gap_ratio").values
            y = np.log(k / self.reference(grids[0], grids[1], grids[2], nu, nub))
            x = self._points(grids[0], grids[1], grids[2], np.full(grids[0].shape, 0.5 * (nu + nub)))
            d.append(y - self._spline.spline(x).reshape(y.shape))
        coef = pair_terms(np.stack(d, axis=-1), design)  # d: (..., pair)
        return tuple(tensor_spline(nodes[:3], fill_holes(coef[..., j]), breaks=self._breaks)[0]
                     for j in range(NPAIRTERMS))

    def covers(self, bond_radius_ratio, modulus_ratio, gap_ratio, poisson, poisson_bond=None) -> np.ndarray:
        """True where :meth:`__call__` answers: inside the box and in a cell with every corner converged."""
        poisson_bond = poisson if poisson_bond is None else poisson_bond
        lam, mr, gap, nu, nub = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in
                                                      (bond_radius_ratio, modulus_ratio, gap_ratio, poisson,
                                                       poisson_bond)))
        ok = np.ones(lam.shape, dtype=bool)
        for (name, _, _), v in zip(AXES, (lam, mr, gap, nu)):
            lo, hi = self.bounds[name]
            ok &= (v >= lo * (1 - 1e-12)) & (v <= hi * (1 + 1e-12))
        lo, hi = self.bounds["poisson"]
        ok &= (nub >= lo - 1e-12) & (nub <= hi + 1e-12)
        x = self._points(lam, mr, gap, 0.5 * (nu + nub))
        return ok & ~self._hole(x).reshape(lam.shape)

    def _points(self, lam, mr, gap, nu) -> np.ndarray:
        return clipped_points(transform(lam, mr, gap, nu), self._spline.nodes)

    @property
    def _nodes(self):
        return self._spline.nodes

    @property
    def _main_spline(self):
        return self._spline.spline

    @property
    def _bad_cell(self):
        return self._spline.bad_cell

    def _hole(self, x: np.ndarray, cells: tuple | None = None) -> np.ndarray:
        return in_bad_cell(x, self._spline.bad_cell, self._spline.nodes, cells)

    def _check_holes(self, x: np.ndarray, cells: tuple | None = None) -> None:
        hit = self._hole(x, cells)
        if np.any(hit):
            i = int(np.flatnonzero(hit)[0])
            values = [inverse_lam(x[i, 0]), math.exp(x[i, 1]), math.exp(x[i, 2]), x[i, 3]]
            point = ", ".join(f"{name} = {v:g}" for v, (name, _, _) in zip(values, AXES))
            raise OutsideDomain(f"the atlas has no converged FE value at a corner of the cell holding ({point}) "
                                f"({self.source}); use method='fe'")


class _ClosedForm:
    """A load's fitted closed form with constants ``p`` as the evaluator's reference, called like it; the
    coupling's is the shear's times -(1 + g/2).  :meth:`on` evaluates it on a :class:`~.closed_form.Terms` the
    loads share (:func:`~.stacked.evaluate_many`: the same values)."""

    def __init__(self, which: str, p: np.ndarray, coupling: bool = False):
        self.which, self.p, self.coupling = which, p, coupling

    def __call__(self, lam, mr, gap, nu, nub):
        from . import closed_form as cf
        from . import closed_form_lateral as cl

        if self.which == "normal":
            return cf.kn(lam, mr, gap, nu, nub, params=self.p)
        k = cl.evaluate(self.which, self.p, lam, mr, gap, nu, nub)
        return cl.coupling(k, gap) if self.coupling else k

    def on(self, t, memo: dict) -> np.ndarray:
        """The values on the flat block ``t``, in its shape; ``memo``: {closed form: values} of ``t``, filled (the
        coupling's shear is the shear load's)."""
        from . import closed_form as cf
        from . import closed_form_lateral as cl

        key = (self.which, self.p.tobytes())
        if key not in memo:
            memo[key] = cf.kn_block(self.p, t) if self.which == "normal" else cl.evaluate_block(self.which, self.p, t)
        k = memo[key]
        return t.shaped(cl.coupling(k, t.gap) if self.coupling else k)


def _reference(params, load: str = "normal"):
    """(function, name) of the evaluator's reference: the load's closed form with ``params`` (default: the
    packaged constants).  Normal load: the packaged ``evaluator_reference``'s constants where there are some
    (:data:`~.closed_form.REFERENCE_RIM_WIDTH_FLOOR`: no rim narrower than the nodes next to the equator resolve),
    else the closed form's, the skeleton if no constants are given or packaged; torsion, bending,
    shear: :mod:`~bondcontact.surrogate.closed_form_lateral` with the packaged ``evaluator_reference``'s
    constants where there are some (:data:`~.closed_form_lateral.REFERENCE_RIM_POWER_FLOOR`: no cusp at Ep = Eb),
    else the closed form's (its starting constants if none are packaged);
    the coupling: the statics -(1 + g/2) times the shear's reference (``params``: the shear's constants)."""
    from . import closed_form as cf
    from . import closed_form_lateral as cl

    if load != "normal":
        which = "shear" if load == "coupling" else load
        if params is None:
            try:
                params = cl.reference_constants(which)
                name = f"closed form ({which})" + (
                    "" if params == cl.constants(which) else
                    f", rim power at least {cl.REFERENCE_RIM_POWER_FLOOR:g} (evaluator_reference)")
            except (OSError, KeyError):
                params, name = cl.START[which], f"closed form ({which}, starting constants: none packaged)"
        else:
            name = f"closed form ({which})"
        p = np.asarray(params, dtype=float)
        if load == "coupling":
            return _ClosedForm("shear", p, coupling=True), f"{name}, times -(1 + g/2)"
        return _ClosedForm(which, p), name
    if params is None:
        try:
            params = cf.reference_constants()
        except (OSError, KeyError):
            return skeleton, "skeleton (no fitted constants)"
        own = params != [cf.constants()["closed_form"]["constants"][n] for n in cf.PARAMETER_NAMES]
        name = "closed form" + (f", rim width at least {cf.REFERENCE_RIM_WIDTH_FLOOR:g} (evaluator_reference)"
                                if own else "")
        return _ClosedForm("normal", np.asarray(params, dtype=float)), name
    return _ClosedForm("normal", np.asarray(params, dtype=float)), "closed form"


_CACHE: dict[tuple[str, str], Atlas] = {}


def load_atlas(path: str | Path | None = None, load: str = "normal") -> Atlas:
    """The :class:`Atlas` of ``load`` in ``path`` (default: the shipped atlas of that load,
    :func:`packaged_atlas`), cached per process."""
    path = Path(path) if path is not None else packaged_atlas(load)
    key = (str(path.resolve()), load)
    if key not in _CACHE:
        if not path.exists():
            raise OutsideDomain(f"no atlas at {path}: build one with `make atlas` or use method='formula' or 'fe'")
        _CACHE[key] = Atlas(path, load)
    return _CACHE[key]
