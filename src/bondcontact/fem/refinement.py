r"""One refinement loop and one error estimate for every finite-element model.

:func:`estimate` is Richardson extrapolation over the last three levels of a
ladder (any refinement ratios), with the observed order:

.. math::  \frac{f_1 - f_0}{f_2 - f_1} = r_{21}^p\,\frac{r_{10}^p - 1}{r_{21}^p - 1},
           \qquad f_\infty = f_2 + \frac{f_2 - f_1}{r_{21}^p - 1},

which for a constant ratio :math:`r` is :math:`p = \ln|d_1/d_2| / \ln r`.  The
estimated relative error of the finest value is :data:`SAFETY_FACTOR` times
its distance to :math:`f_\infty`; when the differences are not monotone (the
asymptotic range is not reached) the order is not observed and the error is
the last difference.  The Grid Convergence Index (Roache 1998, safety factor
1.25 on three levels) is reported beside it.

:func:`refine` solves levels ``start, start*ratio, ...`` until a level is
*accepted*: at least ``min_levels`` levels, the estimated error at most
``rtol`` **and** the last refinement moved the value by at most ``rtol``.  The
second condition guards against an order observed on pre-asymptotic levels
(at Rb/Rp = 0.6, Ep/Eb = 1e-3 the orders of successive triples were 3.4, 1.1,
1.7, 2.2, and the first claimed 7.3e-4 where the truth was 1.6e-3).  The estimated
error is Richardson's plus the largest :func:`imbalance` of its three levels
(their two reactions' disagreement: the round-off floor, which Richardson's
differences cannot see once they are below it) and, in a sweep, the reduced
basis's certified bound (:func:`with_reduced`).  It stops before a level
predicted (:func:`predicted_dofs`) to exceed the :class:`Budget`'s dofs, or
after its levels; :func:`conclude` then raises
:class:`~bondcontact.fem.result.ConvergenceError` naming the case, the error
reached and the limit hit, unless the caller allows an unconverged answer.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

from .result import LOADS, STIFFNESS_UNITS, ConvergenceError, FEResult, Level, check_choice, stiffness_scale

__all__ = ["SAFETY_FACTOR", "GCI_SAFETY_FACTOR", "Estimate", "estimate", "richardson", "Budget", "Refinement",
           "refine", "refine_many", "conclude", "conclude_many", "predicted_dofs"]

#: Factor on the Richardson distance (Roache's conservative value). On a panel of cases (lambda 0.05-1,
#: Ep/Eb 0.2-5) the true error of the finest of three levels was at most 2.7 times the raw distance
#: (tests/test_axisymmetric.py::test_error_estimate_is_conservative).
SAFETY_FACTOR = 3.0
#: Roache's factor of the Grid Convergence Index for three or more levels.
GCI_SAFETY_FACTOR = 1.25


@dataclass(frozen=True)
class Estimate:
    """The error estimate of the finest level of a ladder.

    ``order`` is the observed order (NaN where the differences are not
    monotone, inf where the last two levels agree exactly); ``rel_error`` the
    estimated relative error of ``value`` (inf with fewer than three levels);
    ``change`` the relative change of the last refinement (inf with one level).
    """

    value: float
    extrapolated: float = math.nan
    order: float = math.nan
    rel_error: float = math.inf
    gci: float = math.nan
    change: float = math.inf

    def accepts(self, rtol: float) -> bool:
        return self.rel_error <= rtol and self.change <= rtol


def _order(r21: float, r10: float, d1: float, d2: float) -> float:
    """Observed order from two differences ``d1`` (coarse) and ``d2`` (fine), monotone and shrinking."""
    if math.isclose(r21, r10, rel_tol=1e-12):
        return math.log(abs(d1 / d2)) / math.log(r21)
    from scipy.optimize import brentq

    target = d1 / d2  # > 1

    def g(p):  # increasing in p
        return r21**p * (r10**p - 1.0) / (r21**p - 1.0) - target

    lo, hi = 1e-6, 60.0
    if not g(lo) < 0.0 < g(hi):
        return math.nan
    return float(brentq(g, lo, hi, xtol=1e-14))


def estimate(scales: Sequence[float], values: Sequence[float], safety: float = SAFETY_FACTOR) -> Estimate:
    """Estimate the error of the last of ``values`` solved at mesh ``scales`` (coarse to fine, any ratios)."""
    if len(scales) != len(values):
        raise ValueError(f"{len(scales)} scales but {len(values)} values")
    if len(values) == 0:
        return Estimate(math.nan)
    f2 = float(values[-1])
    if len(values) == 1:
        return Estimate(f2)
    f1 = float(values[-2])
    change = abs(f2 / f1 - 1.0) if f1 != 0.0 else math.inf
    if len(values) == 2:
        return Estimate(f2, change=change)
    f0 = float(values[-3])
    d1, d2 = f1 - f0, f2 - f1
    if d2 == 0.0:
        return Estimate(f2, f2, math.inf, 0.0, 0.0, change)
    if d1 == 0.0 or d1 * d2 < 0.0 or abs(d2) >= abs(d1):
        return Estimate(f2, math.nan, math.nan, abs(d2) / abs(f2), math.nan, change)
    s0, s1, s2 = (float(s) for s in scales[-3:])
    ratio = s2 / s1
    order = _order(s1 / s2, s0 / s1, d1, d2)
    if not math.isfinite(order):
        return Estimate(f2, math.nan, math.nan, abs(d2) / abs(f2), math.nan, change)
    extrapolated = f2 + d2 / (ratio**-order - 1.0)
    distance = abs(f2 - extrapolated)
    return Estimate(f2, extrapolated, order, safety * distance / abs(extrapolated),
                    GCI_SAFETY_FACTOR * distance / abs(f2), change)


def richardson(values: Sequence[float], ratio: float, safety: float = SAFETY_FACTOR) -> tuple[float, float, float]:
    """``(extrapolated, order, rel_error)`` of a ladder refined by the constant ``ratio`` (< 1): :func:`estimate`."""
    scales = [ratio**k for k in range(len(values))]
    est = estimate(scales, values, safety)
    extrapolated = est.value if math.isnan(est.extrapolated) else est.extrapolated
    return extrapolated, est.order, est.rel_error


@dataclass(frozen=True)
class Budget:
    """What refinement may spend: at most ``max_levels`` levels, none predicted past ``max_dofs`` dofs."""

    max_levels: int = 7
    max_dofs: int = 500_000

    def __post_init__(self):
        from ..case import ParameterError

        for name in ("max_levels", "max_dofs"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ParameterError(f"{name} must be a positive integer, got {value!r}")


@dataclass
class Refinement:
    """A solved ladder: its levels, the estimate of the finest, and why refinement stopped."""

    levels: list[Level]
    estimate: Estimate
    converged: bool
    limit: str  # the budget that stopped an unconverged ladder ("" if converged)
    rtol: float


def predicted_dofs(levels: Sequence[Level], ratio: float) -> float:
    """The dofs the next level of a ladder refined by ``ratio`` is expected to have (nan before the first).

    From two levels on, the growth between the last two continues (``n[-1]**2 / n[-2]``).  After one level,
    the least a mesh refined by ``ratio`` grows, ``1/ratio`` (its boundaries alone get that many more
    elements): a second level predicted past the budget exceeds it.  (Not ``ratio**-2`` or ``**-3``: coarse
    meshes are held by the geometry and grow less; the 3D model at Rb/Rp = 0.6 grew 2.11x from mesh scale
    2.25 to 1.5, against 1.5**2 = 2.25.)
    """
    if not levels:
        return math.nan
    if len(levels) == 1:
        return levels[0].ndofs / ratio
    return levels[-1].ndofs ** 2 / levels[-2].ndofs


def _over_budget(levels: Sequence[Level], ratio: float, budget: Budget, s: float) -> str:
    """The limit message if the next level (of scale ``s``) is predicted past ``budget.max_dofs``, else ""."""
    predicted = predicted_dofs(levels, ratio)
    if predicted > budget.max_dofs:
        return (f"max_dofs={budget.max_dofs} (the next level, mesh_scale {s:g}, would have about "
                f"{predicted:.2g} dofs)")
    return ""


def refine(level_at: Callable[[float], Level], start: float, ratio: float, rtol: float,
           budget: Budget = Budget(), min_levels: int = 3, safety: float = SAFETY_FACTOR) -> Refinement:
    """Solve ``level_at(start * ratio**k)`` for k = 0, 1, ... until a level is accepted or the budget is spent."""
    if not 0.0 < ratio < 1.0:
        raise ValueError(f"the refinement ratio must be in (0, 1), got {ratio!r}")
    levels: list[Level] = []
    est = Estimate(math.nan)
    s = float(start)
    limit = f"max_levels={budget.max_levels}"
    while len(levels) < budget.max_levels:
        if over := _over_budget(levels, ratio, budget, s):
            limit = over
            break
        levels.append(level_at(s))
        s *= ratio
        est = with_imbalance(estimate([lv.mesh_scale for lv in levels], [lv.value for lv in levels], safety),
                             levels)
        if len(levels) >= min_levels and est.accepts(rtol):
            break
    converged = len(levels) >= min_levels and est.accepts(rtol)
    return Refinement(levels, est, converged, "" if converged else limit, rtol)


def with_reduced(est: Estimate, levels: Sequence[Level]) -> Estimate:
    """``est`` with the largest certified reduced-basis error of the three levels it rests on added to its
    ``rel_error`` (a sweep's level solved in a reduced basis, :mod:`bondcontact.fem.reduced`, records the
    bound as ``info["reduced_bound"]``: its value is the level's to within that, relative)."""
    bound = max((float(lv.info.get("reduced_bound", 0.0)) for lv in levels[-3:]), default=0.0)
    return replace(est, rel_error=est.rel_error + bound) if bound > 0.0 else est


def imbalance(level: Level) -> float:
    """``|value - check_value| / |value|`` of an exactly solved level: how far its two reactions, equal at
    equilibrium, disagree (the linear solve's residual and the round-off of the reaction sums); 0 where the
    level has no check value or was solved in a reduced basis (there the check is linear in the basis's error,
    the value quadratic: its bound is :func:`with_reduced`'s)."""
    check = float(level.check_value)
    if not math.isfinite(check) or level.value == 0.0 or level.info.get("solved_by") == "reduced":
        return 0.0
    return abs(level.value - check) / abs(level.value)


def with_imbalance(est: Estimate, levels: Sequence[Level]) -> Estimate:
    """``est`` with the largest :func:`imbalance` of the three levels it rests on added to its ``rel_error``: the
    round-off floor under the Richardson estimate, whose three values each carry their solve's round-off.
    Where the value is small against the matrix's scale (a soft bond's torsion, Rb/Rp 0.045, Lc/Rp 0.3,
    Ep/Eb 100, about 2e-3 of the normalisation) the levels' imbalances were 0.6-7e-8 while Richardson claimed
    1-2e-8, and the values of two solvers' round-off (a6df8bb's and c11958d's) differed by up to 6.6e-8."""
    off = max((imbalance(lv) for lv in levels[-3:]), default=0.0)
    return replace(est, rel_error=est.rel_error + off) if off > 0.0 else est


def refine_many(level_at_many: Callable[[float, list], dict], keys: Sequence, start: float, ratio: float,
                rtol: float, budget: Budget = Budget(), min_levels: int = 3, safety: float = SAFETY_FACTOR,
                finish: Callable[[object, Refinement], None] | None = None) -> dict:
    """:func:`refine` for several problems that share their mesh levels (one geometry, several moduli).

    ``level_at_many(s, active)`` solves the level of scale ``s`` for every key of ``active`` (meshing and
    assembling it once) and returns ``{key: Level}``.  Each key keeps its own ladder, estimate and stopping
    rule, exactly :func:`refine`'s: a key stops when its level is accepted or its budget is spent, the others
    go on, and refinement continues until every key has stopped.  So each key gets the levels and values
    :func:`refine` gives it alone (its criterion is never loosened), while a level is built once for all the
    keys still refining.  ``finish(key, refinement)`` is called as each key stops, while the level it stopped
    on is still the last one ``level_at_many`` built (for work on that level's solution, as the lateral
    matrix needs).  Returns ``{key: Refinement}``.
    """
    if not 0.0 < ratio < 1.0:
        raise ValueError(f"the refinement ratio must be in (0, 1), got {ratio!r}")
    levels: dict = {k: [] for k in keys}
    est: dict = {k: Estimate(math.nan) for k in keys}
    limit: dict = {k: f"max_levels={budget.max_levels}" for k in keys}
    out: dict = {}

    def stop(k):
        converged = len(levels[k]) >= min_levels and est[k].accepts(rtol)
        out[k] = Refinement(levels[k], est[k], converged, "" if converged else limit[k], rtol)
        if finish is not None:
            finish(k, out[k])

    active = list(keys)
    s = float(start)
    while active:
        going = []
        for k in active:
            lv = levels[k]
            if len(lv) >= budget.max_levels:
                stop(k)
            elif over := _over_budget(lv, ratio, budget, s):
                limit[k] = over
                stop(k)
            else:
                going.append(k)
        if not going:
            break
        solved = level_at_many(s, going)
        s *= ratio
        active = []
        for k in going:
            levels[k].append(solved[k])
            est[k] = with_imbalance(with_reduced(estimate([lv.mesh_scale for lv in levels[k]],
                                                          [lv.value for lv in levels[k]], safety), levels[k]),
                                    levels[k])
            if len(levels[k]) >= min_levels and est[k].accepts(rtol):
                stop(k)
            else:
                active.append(k)
    return {k: out[k] for k in keys}


def conclude(ref: Refinement, *, model: str, case, label: str, loaded_section: str, kinematics: str = "linear",
             started: tuple[float, float], allow_unconverged: bool = False, load: str = "normal") -> FEResult:
    """The :class:`FEResult` of a ladder; raise :class:`ConvergenceError` if it did not converge.

    The levels' ``value`` is the normal force (N) for ``load="normal"`` and the
    load's stiffness (:data:`~bondcontact.fem.result.STIFFNESS_UNITS`) for the
    others.  ``started`` is ``(time.perf_counter(), time.process_time())`` at
    the start of the solve.
    """
    check_choice("load", load, LOADS)
    finest = ref.levels[-1]
    est = ref.estimate
    nan = math.nan
    if load == "normal":
        F = finest.value
        per_unit = case.h  # stiffness F/h from the force (divided, so that it is stiffness_N_per_m exactly)
        quantity = "force"
    else:
        F = nan
        per_unit = 1.0
        quantity = f"{load} stiffness"
    result = FEResult(
        model=model,
        normal_force_N=F,
        normal_force_normalised=F / (case.Ep * case.Rp**2),
        stiffness_N_per_m=F / case.h,
        estimated_rel_error=est.rel_error,
        ndofs=finest.ndofs,
        wall_time_s=time.perf_counter() - started[0],
        extrapolated_force_N=est.extrapolated if load == "normal" else nan,
        observed_order=est.order,
        gci=est.gci,
        midplane_force_N=finest.check_value if load == "normal" else nan,
        loaded_section=loaded_section,
        kinematics=kinematics,
        element_order=finest.element_order,
        mesh_scale=finest.mesh_scale,
        converged=ref.converged,
        levels=[lv.as_dict() for lv in ref.levels],
        timings={
            "mesh_s": sum(lv.t_mesh_s for lv in ref.levels),
            "assemble_s": sum(lv.t_assemble_s for lv in ref.levels),
            "solve_s": sum(lv.t_solve_s for lv in ref.levels),
            "cpu_s": time.process_time() - started[1],  # robust to other load on a shared machine
        },
        case=case.as_dict(),
        load=load,
        stiffness=finest.value / per_unit,
        stiffness_unit=STIFFNESS_UNITS[load],
        stiffness_normalised=finest.value / per_unit / stiffness_scale(load, case.Ep, case.Rp),
        extrapolated_stiffness=est.extrapolated / per_unit,
        midplane_stiffness=finest.check_value / per_unit,
    )
    if not ref.converged and not allow_unconverged:
        raise ConvergenceError(
            f"the {model} FE {quantity} did not converge to rtol={ref.rtol:g} for {label}: estimated relative error "
            f"{est.rel_error:.2g}, last refinement changed it by {est.change:.2g}, after {len(ref.levels)} mesh "
            f"levels (finest mesh_scale {finest.mesh_scale:g}, {finest.ndofs} dofs); refinement stopped by "
            f"{ref.limit}. Loosen rtol or raise that limit.",
            result,
        )
    return result


def conclude_many(refs: dict, cases: Sequence, errors: str, label: Callable[[object], str], **options) -> list:
    """:func:`conclude` each of :func:`refine_many`'s ladders (``refs[k]`` of ``cases[k]``); a ladder that did not
    converge raises its :class:`ConvergenceError` (``errors="raise"``) or takes its place in the list
    (``errors="return"``); ``options`` go to :func:`conclude`."""
    out: list = []
    for k, case in enumerate(cases):
        try:
            out.append(conclude(refs[k], case=case, label=label(case), **options))
        except ConvergenceError as exc:
            if errors == "raise":
                raise
            out.append(exc)
    return out
