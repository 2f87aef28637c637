"""One entry point for finite-element solves: the cheapest model a case needs.

The paper's scene and load are axisymmetric, so ``model="auto"`` always picks
the 2D axisymmetric model (:mod:`bondcontact.axisymmetric`); the 3D model
(:mod:`bondcontact.solid3d`, the paper's ANSYS set-up) is there for
cross-checks and for future loads that break the symmetry.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

from .case import BondedPair, ParameterError

__all__ = ["FEResult", "solve_case", "MODELS", "LOADED_SECTION_BCS", "KINEMATICS"]

MODELS = ("auto", "axisymmetric", "3d")
LOADED_SECTION_BCS = ("free", "clamped")
KINEMATICS = ("linear", "nonlinear")


@dataclass
class FEResult:
    """What one finite-element solve returns (the whole body: both spheres and the bond).

    ``normal_force_N`` is the magnitude of the compressive force that holds the
    two loaded sections at overlap ``h``; ``stiffness_N_per_m = F/h``.
    ``estimated_rel_error`` is the estimated relative error of the force
    (Richardson extrapolation over mesh levels), and ``normal_force_N`` is the
    value on the finest mesh solved, not the extrapolated one.
    """

    model: str
    normal_force_N: float
    normal_force_normalised: float  # Fn / (Ep Rp^2)
    stiffness_N_per_m: float
    estimated_rel_error: float
    ndofs: int
    wall_time_s: float
    extrapolated_force_N: float = float("nan")
    observed_order: float = float("nan")
    midplane_force_N: float = float("nan")
    loaded_section: str = "free"
    kinematics: str = "linear"
    element_order: int = 2
    mesh_scale: float = float("nan")
    converged: bool = True
    model_choice: str = ""
    levels: list[dict] = field(default_factory=list)
    timings: dict = field(default_factory=dict)
    case: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        return asdict(self)


def _resolve_model(model: str) -> tuple[str, str]:
    if model not in MODELS:
        raise ParameterError(f"model must be one of {MODELS}, got {model!r}")
    if model == "auto":
        return "axisymmetric", "auto: the case and its load are axisymmetric, so the 2D axisymmetric model is used"
    return model, f"{model}: chosen explicitly"


def solve_case(
    case: BondedPair,
    rtol: float = 1e-3,
    model: str = "auto",
    loaded_section: str = "free",
    kinematics: str = "linear",
    **options,
) -> FEResult:
    """Solve one case with the model asked for, refining until the force's estimated error is below ``rtol``."""
    if loaded_section not in LOADED_SECTION_BCS:
        raise ParameterError(f"loaded_section must be one of {LOADED_SECTION_BCS}, got {loaded_section!r}")
    if kinematics not in KINEMATICS:
        raise ParameterError(f"kinematics must be one of {KINEMATICS}, got {kinematics!r}")
    chosen, why = _resolve_model(model)
    if chosen == "axisymmetric":
        if kinematics == "nonlinear":
            from .nonlinear import solve as solve_nonlinear

            result = solve_nonlinear(case, rtol=rtol, loaded_section=loaded_section, **options)
        else:
            from .axisymmetric import solve

            result = solve(case, rtol=rtol, loaded_section=loaded_section, **options)
    else:
        if kinematics == "nonlinear":
            raise ParameterError("kinematics='nonlinear' is available for the axisymmetric model only")
        from .solid3d import solve

        result = solve(case, rtol=rtol, loaded_section=loaded_section, **options)
    result.model_choice = why
    return result
