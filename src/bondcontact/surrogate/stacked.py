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
    interpolate with the same knots and degrees."""
    return (type(a) is type(b) and len(a._nodes) == len(b._nodes)
            and all(np.array_equal(p, q) for p, q in zip(a._nodes, b._nodes))
            and _same_spline(a._main_spline, b._main_spline))


def stacked(evaluators: tuple, which: str):
    """One NdBSpline of the evaluators' ``which`` splines (``"main"``, or ``"pairs"``: each one's three pair
    corrections), their coefficients along a trailing axis (column j: the j-th spline), or None if their knots or
    degrees differ; kept by the first evaluator.  scipy evaluates the B-spline basis of a point once for all
    columns."""
    from scipy.interpolate import NdBSpline

    cache = evaluators[0].__dict__.setdefault("_stacks", {})
    key = (evaluators[1:], which)
    if key not in cache:
        splines = [e._main_spline for e in evaluators] if which == "main" else [s for e in evaluators for s in e._pairs]
        first = splines[0]
        same = all(_same_spline(first, s) and s.c.ndim == len(s.t) for s in splines)
        cache[key] = (NdBSpline(first.t, np.stack([s.c for s in splines], axis=-1), first.k,
                                extrapolate=first.extrapolate) if same else None)
    return cache[key]


def evaluate_many(evaluators: dict, arrays, shared: tuple | None = None) -> dict:
    """Every evaluator's ``__call__`` at the same points: ``{key: values, or the OutsideDomain it raised}``.

    ``evaluators``: {key: :class:`Atlas` or :class:`~.unequal.RadiusFactor`}; ``arrays``: the broadcast arrays
    their ``__call__`` takes (an Atlas's ``(lam, mr, gap, nu, nub)``, a factor's ``(lam, mr, gap, nu, r)``).
    Each evaluator checks its domain and holes as its ``__call__`` does (the same messages); those on one grid
    (the same nodes, knots and degrees: the lateral atlas's four loads, the unequal-radius factor's five) share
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
