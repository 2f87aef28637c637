"""Several atlas loads at the same points at once: :func:`evaluate_many`, which :func:`bondcontact.stiffness` uses.

Each load gives what its own evaluator's ``__call__`` gives (:class:`~.evaluator.Atlas`,
:class:`~.unequal.RadiusFactor`: the same values, refusals and messages); the loads on one grid share the
transformed points, the hole cells and one evaluation of their splines stacked along a trailing axis of one
scipy ``NdBSpline``.  It drives the two classes' ``__call__`` steps (``_check_domain``, ``_at``,
``_check_holes``, ``_finish``) and reads their splines and nodes, so it belongs with them.
"""

from __future__ import annotations

import numpy as np

from .terms import Terms
from .evaluator import NPAIRTERMS, Atlas, OutsideDomain, cell_index

__all__ = ["evaluate_many", "stacked"]


def _same_spline(a, b) -> bool:
    """Whether two NdBSplines have the same knots and degrees (so their coefficients stack)."""
    return (a.k == b.k and len(a.t) == len(b.t) and all(np.array_equal(p, q) for p, q in zip(a.t, b.t))
            and a.extrapolate == b.extrapolate)


def _same_grid(a, b) -> bool:
    """Whether two evaluators (:class:`Atlas`, :class:`~.unequal.RadiusFactor`) clip to the same nodes and
    interpolate with the same degrees, and so stack (:func:`stacked`: on their knots' union if theirs differ)."""
    return (type(a) is type(b) and len(a._nodes) == len(b._nodes)
            and all(np.array_equal(p, q) for p, q in zip(a._nodes, b._nodes))
            and _common_knots([a._main_spline, b._main_spline]) is not None)


def _common_knots(splines) -> tuple | None:
    """Per axis, the union of the splines' knots (each value at its largest multiplicity), if they have the same
    degrees, end knots and extrapolation; else None.  Every spline is one on the union's knots too: a spline
    space holds those of its knots' subsets (knot insertion, :func:`_on_knots`)."""
    first = splines[0]
    if any(s.k != first.k or len(s.t) != len(first.t) or s.extrapolate != first.extrapolate
           or s.c.ndim != len(s.t) for s in splines):
        return None
    out = []
    for axis, k in enumerate(first.k):
        ts = [s.t[axis] for s in splines]
        if any(t[0] != ts[0][0] or t[-1] != ts[0][-1] for t in ts):
            return None
        values = np.unique(np.concatenate(ts))
        counts = np.max([[np.count_nonzero(t == v) for v in values] for t in ts], axis=0)
        if counts[0] != k + 1 or counts[-1] != k + 1 or np.any(counts[1:-1] > k + 1):
            return None
        out.append(np.repeat(values, counts))
    return tuple(out)


def _on_knots(spline, knots: tuple) -> np.ndarray:
    """The coefficients of ``spline`` (an NdBSpline) on ``knots`` (per axis a superset of its own, as
    :func:`_common_knots` gives): per axis, Boehm's knot insertion (scipy's ``insert``) applied to the unit
    coefficient vectors gives the linear map from the old coefficients to the new ones."""
    from scipy.interpolate import BSpline, insert

    c = spline.c
    for axis, (old, new, k) in enumerate(zip(spline.t, knots, spline.k)):
        if np.array_equal(old, new):
            continue
        extra = list(new)
        for v in old:
            extra.remove(v)
        n_old, n_new = len(old) - k - 1, len(new) - k - 1
        T = np.empty((n_new, n_old))
        for i in range(n_old):
            b = BSpline(old, np.eye(n_old)[i], k)
            for v in extra:
                b = insert(v, b)
            if not np.array_equal(b.t, new):
                raise ValueError("knot insertion did not give the common knots")
            T[:, i] = b.c[:n_new]
        c = np.moveaxis(np.tensordot(T, c, axes=(1, axis)), 0, axis)
    return c


def stacked(evaluators: tuple, which: str):
    """One NdBSpline of the evaluators' ``which`` splines (``"main"``, or ``"pairs"``: each one's three pair
    corrections), their coefficients along a trailing axis (column j: the j-th spline), or None if their
    degrees or end knots differ; kept by the first evaluator.  scipy evaluates the B-spline basis of a point once
    for all columns.  Splines whose knots differ (the torsion's and bending's break at Ep = Eb, the shear's
    none) are stacked on their knots' union (:func:`_common_knots`, :func:`_on_knots`): the same splines, their
    values the same to round-off (``tests/test_surrogate_fast_path.py``)."""
    from .bspline import TensorSpline

    cache = evaluators[0].__dict__.setdefault("_stacks", {})
    key = (evaluators[1:], which)
    if key not in cache:
        splines = [e._main_spline for e in evaluators] if which == "main" else [s for e in evaluators for s in e._pairs]
        first = splines[0]
        knots = _common_knots(splines)
        if knots is None:
            cache[key] = None
        else:
            same = all(_same_spline(first, s) for s in splines)
            coefficients = [s.c if same else _on_knots(s, knots) for s in splines]
            cache[key] = TensorSpline(first.t if same else knots, np.stack(coefficients, axis=-1), first.k,
                                   extrapolate=first.extrapolate)
    return cache[key]


def evaluate_many(evaluators: dict, arrays, shared: tuple | None = None) -> dict:
    """Every evaluator's ``__call__`` at the same points: ``{key: values, or the OutsideDomain it raised}``.

    ``evaluators``: {key: :class:`Atlas` or :class:`~.unequal.RadiusFactor`}; ``arrays``: the broadcast arrays
    their ``__call__`` takes (an Atlas's ``(lam, mr, gap, nu, nub)``, a factor's ``(lam, mr, gap, nu, r)``).
    Each evaluator checks its domain and holes as its ``__call__`` does (the same messages); those on one grid
    (the same nodes, knots and degrees: the lateral atlas's torsion and bending, whose splines break at Ep = Eb,
    its shear and coupling, and the unequal-radius factor's five) share
    the transformed, clipped points and one evaluation of their splines stacked (:func:`stacked`), which gives
    each column the value of the evaluator's own spline (and the cells of the hole checks).  Otherwise
    (their knots differ) each evaluates its own.  The Atlases' closed-form references share one
    :class:`~.closed_form.Terms` of ``arrays`` and their common closed forms (``shared``: ``(terms, memo)`` to
    share them with another call on the same arrays; made here if None)."""
    groups: list[list] = []
    for key, ev in evaluators.items():
        group = next((g for g in groups if _same_grid(g[0][1], ev)), None)
        if group is None:
            groups.append([(key, ev)])
        else:
            group.append((key, ev))
    if shared is None and any(isinstance(ev, Atlas) for ev in evaluators.values()):
        shared = (Terms(*arrays), {})
    out = {}
    for group in groups:
        x, cells, ok = None, None, []
        for key, ev in group:  # in the order __call__ checks: domain, then the holes at the clipped points
            try:
                ev._check_domain(arrays)
                if x is None:
                    x = ev._at(arrays)
                    if any(e._bad_cell.any() for _, e in group):
                        cells = cell_index(x, ev._nodes)
                ev._check_holes(x, cells)
            except OutsideDomain as exc:
                out[key] = exc
                continue
            ok.append((key, ev))
        if not ok:
            continue
        evs = tuple(ev for _, ev in ok)
        spline = stacked(evs, "main") if len(evs) > 1 else None
        y = spline(x) if spline is not None else None
        # the pair corrections (three per atlas) stack even for one atlas
        pairs = stacked(evs, "pairs") if all(getattr(e, "_pairs", None) is not None for e in evs) else None
        stacked_pairs = {}

        def pair_values(xk, j):  # the group's rows xk are the same for every atlas: evaluated once
            if "v" not in stacked_pairs:
                stacked_pairs["v"] = pairs(xk)
            return (stacked_pairs["v"][:, NPAIRTERMS * j + i] for i in range(NPAIRTERMS))

        for j, (key, ev) in enumerate(ok):
            yj = ev._main_spline(x) if y is None else y[:, j]
            out[key] = ev._finish(yj, x, arrays, None if pairs is None else (lambda xk, j=j: pair_values(xk, j)),
                                  shared)
    return out
