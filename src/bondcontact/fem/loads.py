"""The loads a bond stiffness can be asked for, and the finite-element function that computes each.

A load is available when a function ``stiffness(case, load, rtol) -> (value, estimated_rel_error)`` is
registered for it (:func:`register`; one function may serve several loads): ``value`` is the stiffness per
unit *relative* motion of the two loaded sections (the spheres' equatorial sections, each moving by half of
it), normalised as :func:`normalisation` says; ``estimated_rel_error`` its estimated relative error (the FE
ladder's; NaN where the model gives the value without an estimate of its own).  The atlas
(:mod:`bondcontact.studies.atlas`), the evaluator and ``bondcontact stiffness`` read this registry only, so a
load is one :func:`register` call, and every consumer fills it in.

Registered: the normal load and, through :func:`bondcontact.fem.models.solve_case` (Fourier-mode
axisymmetric elasticity: the half model for an equal pair, the full pair otherwise), torsion, bending and
shear, and the shear-bending coupling (the lateral matrix's moment about the particle's (sphere i's) centre
per relative translation, read from the shear solve; for an equal pair both centres give the same).  A load
the model cannot do for a case raises :class:`LoadUnavailable` with the model's reason, before any work.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

from ..case import BondedPair, ParameterError

__all__ = ["LOADS", "UNITS", "MISSING", "Stiffness", "StiffnessMany", "register", "available", "reason_missing",
           "fe_stiffness", "fe_stiffness_moduli", "fe_stiffness_cases", "normalisation", "lateral_matrix",
           "LoadUnavailable", "clear_caches"]

#: every load of the stiffness set, in the order the atlas and the JSON list them.
LOADS: tuple[str, ...] = ("normal", "torsion", "bending", "shear", "coupling")

#: SI unit of each stiffness (per unit relative motion of the sections); the coupling is a moment per translation.
UNITS: dict[str, str] = {"normal": "N/m", "torsion": "N m/rad", "bending": "N m/rad", "shear": "N/m",
                         "coupling": "N"}

#: why a load is not available, for a load no function is registered for.
MISSING: dict[str, str] = {load: "not computed: no finite-element model of this load is registered"
                           for load in LOADS}

#: (case, load, rtol) -> (normalised stiffness, estimated relative error); raises ConvergenceError if the
#: ladder stops before rtol
Stiffness = Callable[[BondedPair, str, float], tuple[float, float]]

#: (cases, load, rtol) -> per case, (stiffness, estimate) or the ConvergenceError of its ladder: the same values
#: as ``Stiffness`` of each case, computed on mesh levels the cases share (one geometry; any moduli and Poisson
#: ratios: bondcontact.fem.axisymmetric.SWEPT_FIELDS)
StiffnessMany = Callable[[Sequence[BondedPair], str, float], list]

_REGISTRY: dict[str, Stiffness] = {}
#: load -> (the Stiffness it goes with, StiffnessMany): used only while that Stiffness is the registered one
_MANY: dict[str, tuple[Stiffness, StiffnessMany]] = {}


class LoadUnavailable(ParameterError):
    """A load was asked for that no registered model computes (for this case)."""


def register(load: str, function: Stiffness, many: StiffnessMany | None = None) -> None:
    """Make ``load`` available, computed by ``function(case, load, rtol)``.

    ``many(cases, load, rtol)``, if given, computes the same for several cases of one geometry at once
    (:func:`fe_stiffness_cases`); without it, that loops over ``function``.
    """
    if load not in LOADS:
        raise ValueError(f"unknown load {load!r}; allowed: {', '.join(LOADS)}")
    _REGISTRY[load] = function
    if many is None:
        _MANY.pop(load, None)
    else:
        _MANY[load] = (function, many)


def available() -> tuple[str, ...]:
    """The loads some model computes, in :data:`LOADS` order."""
    return tuple(load for load in LOADS if load in _REGISTRY)


def reason_missing(load: str) -> str:
    """Why ``load`` is not available ('' if it is)."""
    if load not in LOADS:
        raise ValueError(f"unknown load {load!r}; allowed: {', '.join(LOADS)}")
    return "" if load in _REGISTRY else MISSING[load]


def normalisation(load: str) -> str:
    """What the normalised stiffness of ``load`` is divided by (Ei and powers of Ri, particle i)."""
    return {"normal": "Ei Ri", "shear": "Ei Ri", "torsion": "Ei Ri^3", "bending": "Ei Ri^3",
            "coupling": "Ei Ri^2"}[load]


def fe_stiffness(case: BondedPair, load: str, rtol: float) -> tuple[float, float]:
    """The normalised FE stiffness of ``load`` for ``case`` and its estimated relative error.

    Raises :class:`LoadUnavailable` naming the load and why, for a load no model computes (for this case);
    a ladder that does not converge raises :class:`~bondcontact.fem.result.ConvergenceError` as the models do.
    """
    if load not in _REGISTRY:
        raise LoadUnavailable(f"load {load!r}: {reason_missing(load)}; available: {', '.join(available())}")
    return _REGISTRY[load](case, load, rtol)


def fe_stiffness_moduli(case: BondedPair, load: str, modulus_ratios: Sequence[float], rtol: float) -> list:
    """:func:`fe_stiffness` of ``case`` at each Ep/Eb of ``modulus_ratios``: :func:`fe_stiffness_cases` of those."""
    from dataclasses import replace

    return fe_stiffness_cases([replace(case, modulus_ratio=float(m)) for m in modulus_ratios], load, rtol)


def fe_stiffness_cases(cases: Sequence[BondedPair], load: str, rtol: float) -> list:
    """:func:`fe_stiffness` of each of ``cases`` (one geometry: they may differ in their moduli and Poisson
    ratios only): per case ``(value, estimate)``, or the :class:`~bondcontact.fem.result.ConvergenceError` of
    a ladder that stopped before rtol.

    Through the load's ``many`` function where one is registered (the geometry's mesh levels shared by every
    case), else one :func:`fe_stiffness` per case.  :class:`LoadUnavailable` before any work, as there.
    """
    if load not in _REGISTRY:
        raise LoadUnavailable(f"load {load!r}: {reason_missing(load)}; available: {', '.join(available())}")
    function = _REGISTRY[load]
    if load in _MANY and _MANY[load][0] is function:
        return _MANY[load][1](list(cases), load, rtol)
    return _one_by_one(function, cases, load, rtol)


def _one_by_one(function: Stiffness, cases: Sequence[BondedPair], load: str, rtol: float) -> list:
    """``function`` of each case, a ladder's ConvergenceError in place of its value."""
    from .result import ConvergenceError

    out = []
    for case in cases:
        try:
            out.append(function(case, load, rtol))
        except ConvergenceError as exc:
            out.append(exc)
    return out


def _checked(case: BondedPair, load: str) -> None:
    from .models import check_load

    try:
        check_load("shear" if load == "coupling" else load, "auto", "linear", case)
    except ParameterError as exc:
        raise LoadUnavailable(f"load {load!r} for {case.label()}: {exc}") from None


#: the shear solves of the last geometry, whose lateral matrices also give the coupling: (case, rtol) -> FEResult.
#: Every modulus ratio and Poisson pair of the geometry is kept (a few kB each), as the atlas asks for the
#: shear at all of them before the coupling at all of them (one case at a time for the full pair): keeping
#: only the last solve redid every shear solve but the last one for the coupling.
_LAST_SHEAR: dict = {}


def clear_caches() -> None:
    """Forget the kept shear solves (:data:`_LAST_SHEAR`, :data:`_LAST_SHEAR_SWEEP`) and the sweeps' kept meshes
    (:mod:`bondcontact.fem.mesh_reuse`): for a benchmark that changes what their keys do not hold (a meshing
    option) between runs."""
    from . import mesh_reuse

    _LAST_SHEAR.clear()
    _LAST_SHEAR_SWEEP.clear()
    mesh_reuse.clear()


def _geometry(case: BondedPair) -> tuple:
    """``case`` without its materials (moduli and Poisson ratios: an atlas job's cases of one geometry): the
    cases whose shear solves :data:`_LAST_SHEAR` keeps together."""
    from .axisymmetric import geometry

    return geometry(case)


def _solve(case: BondedPair, load: str, rtol: float):
    from .models import solve_case

    if load == "shear":
        key = (case, rtol)
        if key not in _LAST_SHEAR:
            if any(_geometry(c) != _geometry(case) or r != rtol for c, r in _LAST_SHEAR):
                _LAST_SHEAR.clear()
            _LAST_SHEAR[key] = solve_case(case, rtol=rtol, model="auto", loaded_section="free", load="shear")
        return _LAST_SHEAR[key]
    return solve_case(case, rtol=rtol, model="auto", loaded_section="free", load=load)


def _fe(case: BondedPair, load: str, rtol: float) -> tuple[float, float]:
    """The FE stiffness of ``load``, frictionless loaded sections (the paper's set-up), normalised by
    Ep Rp (normal, shear), Ep Rp^3 (torsion, bending) or Ep Rp^2 (coupling)."""
    _checked(case, load)
    if load == "coupling":
        result = _solve(case, "shear", rtol)
        coupling = result.lateral_stiffness_matrix["coupling"]
        return coupling / (case.Ep * case.Rp**2), math.nan  # refined with the shear, no estimate of its own
    result = _solve(case, load, rtol)
    if load == "normal":
        return result.stiffness_N_per_m / (case.Ep * case.Rp), result.estimated_rel_error
    return result.stiffness_normalised, result.estimated_rel_error


#: the last shear sweep, whose finest levels also give the coupling: (cases, rtol, kernel, factorisation) -> results
_LAST_SHEAR_SWEEP: dict = {}


def _solve_cases(cases: Sequence[BondedPair], load: str, rtol: float) -> list | None:
    """The shared-level sweep of the model ``solve_case(model="auto")`` picks for these cases (one geometry), or
    None where that model has none (then the cases are solved one by one)."""
    from .models import resolve_model

    chosen = {resolve_model("auto", c, load)[0] for c in cases}
    if len(chosen) != 1:
        return None  # an equal and an unequal pair in one list: each to its own model
    (chosen,) = chosen
    cases = tuple(cases)
    if chosen not in ("axisymmetric", "axisymmetric_pair"):
        return None
    if load == "normal":
        if chosen == "axisymmetric_pair":
            from .axisymmetric_pair import solve_cases
        else:
            from .axisymmetric import solve_cases

        return solve_cases(cases, rtol=rtol, loaded_section="free", errors="return")
    if chosen == "axisymmetric_pair":
        from .fourier_pair import solve_cases
    else:
        from .fourier_moduli import solve_cases

    # lateral=False: a sweep's consumers read the load's own value and, for the coupling, the shear class's
    # own moment (:func:`_coupling`), never the other class's entries of the lateral matrix, whose one more
    # factorisation on each modulus's finest level was a third of a bending sweep (benchmarks/bench_atlas_batch.py)
    if load == "shear":
        from . import linalg, mesh2d, reduced

        # another kernel, factorisation or reduced-basis switch: solved anew
        key = (cases, rtol, mesh2d.KERNEL, linalg.FACTORISATION, reduced.ENABLED)
        if key not in _LAST_SHEAR_SWEEP:
            _LAST_SHEAR_SWEEP.clear()
            _LAST_SHEAR_SWEEP[key] = solve_cases(cases, "shear", rtol=rtol, loaded_section="free",
                                                 errors="return", lateral=False)
        return _LAST_SHEAR_SWEEP[key]
    return solve_cases(cases, load, rtol=rtol, loaded_section="free", errors="return", lateral=False)


def _coupling(result) -> float:
    """The coupling (N) of a shear result from its finest level's forces.  The half model: the shear class's
    moment conjugate to the rotation ``w`` per unit translation ``t``, halved as every load's value is (per
    relative motion) -- the ``coupling`` of :func:`bondcontact.fem.lateral.lateral_summary`, ``S[1, 0] / 2``,
    which needs no bending-class solve.  The full pair: :func:`bondcontact.fem.fourier_pair.coupling_of`."""
    if result.model == "axisymmetric_pair":
        from .fourier_pair import coupling_of

        return coupling_of(result)
    return 0.5 * result.levels[-1]["info"]["section_forces"]["shear"]["w,t"]


def _fe_many(cases: Sequence[BondedPair], load: str, rtol: float) -> list:
    """:func:`_fe` of each of ``cases`` (one geometry), on mesh levels they share."""
    from .result import ConvergenceError

    for case in cases:
        _checked(case, load)
    results = _solve_cases(cases, "shear" if load == "coupling" else load, rtol)
    if results is None:
        return _one_by_one(_fe, cases, load, rtol)
    out = []
    for c, result in zip(cases, results):
        if isinstance(result, ConvergenceError):
            out.append(result)
        elif load == "coupling":
            out.append((_coupling(result) / (c.Ep * c.Rp**2), math.nan))
        elif load == "normal":
            out.append((result.stiffness_N_per_m / (c.Ep * c.Rp), result.estimated_rel_error))
        else:
            out.append((result.stiffness_normalised, result.estimated_rel_error))
    return out


def lateral_matrix(case: BondedPair, rtol: float) -> dict:
    """The pair's lateral stiffness matrix (SI, with its units and convention) from the shear solve
    (:func:`bondcontact.fem.lateral.lateral_summary`); :class:`LoadUnavailable` where the model has none."""
    _checked(case, "shear")
    return _solve(case, "shear", rtol).lateral_stiffness_matrix


for _load in LOADS:
    register(_load, _fe, _fe_many)
