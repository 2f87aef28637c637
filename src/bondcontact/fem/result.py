"""What every finite-element model returns: one level record, one result type, one error.

:class:`Level` is one mesh of a refinement ladder (the same fields for the
axisymmetric, 3D and finite-strain models); :class:`FEResult` is a converged
(or, asked for, a flagged unconverged) answer with its ladder;
:class:`ConvergenceError` is what any model raises when refinement stops
before the answer met its tolerance.  The option values shared by the models
(:data:`LOADED_SECTIONS`, :data:`LOADS`, :func:`check_choice`) are written here once.

Every load reports a stiffness per unit *relative* motion of the two loaded
sections (each moves by half of it): N/m for the normal load (F/h) and shear,
N m/rad for torsion and bending; normalised by Ep Rp (forces per length) or
Ep Rp^3 (moments per angle).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field, fields

from ..case import ParameterError

__all__ = ["LOADED_SECTIONS", "KINEMATICS", "ELEMENT_ORDERS", "LOADS", "STIFFNESS_UNITS", "NORMAL_ONLY_KEYS",
           "stiffness_scale", "check_choice", "Level", "FEResult", "ConvergenceError"]

#: Radial (in 3D: in-plane) displacement on the loaded sections: free (a frictionless platen) or clamped.
LOADED_SECTIONS = ("free", "clamped")
#: Small-strain or finite-strain kinematics.
KINEMATICS = ("linear", "nonlinear")
#: Polynomial degree of the displacement elements.
ELEMENT_ORDERS = (1, 2)
#: The loads: relative overlap (normal), relative rotation about the bond axis (torsion) or a transverse
#: axis (bending), relative transverse translation (shear) of the two loaded sections.
LOADS = ("normal", "torsion", "bending", "shear")
#: SI unit of each load's stiffness.
STIFFNESS_UNITS = {"normal": "N/m", "torsion": "N m/rad", "bending": "N m/rad", "shear": "N/m"}
#: FEResult keys that only the normal load has (its force); other loads leave them out of as_dict().
NORMAL_ONLY_KEYS = ("normal_force_N", "normal_force_normalised", "stiffness_N_per_m", "extrapolated_force_N",
                    "midplane_force_N")


def stiffness_scale(load: str, Ep: float, Rp: float) -> float:
    """The stiffness unit of the normalised outputs: Ep Rp (normal, shear) or Ep Rp^3 (torsion, bending)."""
    check_choice("load", load, LOADS)
    return Ep * Rp if load in ("normal", "shear") else Ep * Rp**3


def check_choice(name: str, value: object, allowed: Sequence) -> object:
    """Return ``value`` if it is one of ``allowed``; else raise :class:`ParameterError` naming both."""
    if isinstance(value, bool) or value not in allowed:
        raise ParameterError(f"{name} must be one of {tuple(allowed)}, got {value!r}")
    return value


@dataclass(frozen=True)
class Level:
    """One mesh level: the refined quantity, its cross-check and what the level cost.

    ``value`` is the quantity the ladder refines (the normal force in N for
    the normal load); ``check_value`` the same quantity from an independent
    reaction (the mid-plane's: equal at equilibrium).  Times are wall-clock
    seconds; ``peak_rss_mb`` the process's high-water mark after the level.
    ``info`` holds model-specific extras (linear-solver statistics, Newton
    iterations), JSON-serialisable.
    """

    mesh_scale: float
    element_order: int
    ndofs: int
    value: float
    check_value: float = math.nan
    min_scaled_jacobian: float = math.nan
    t_mesh_s: float = 0.0
    t_assemble_s: float = 0.0
    t_solve_s: float = 0.0
    peak_rss_mb: float = math.nan
    info: Mapping = field(default_factory=dict)

    @property
    def wall_time_s(self) -> float:
        return self.t_mesh_s + self.t_assemble_s + self.t_solve_s

    def as_dict(self) -> dict:
        # the fields as they are (numbers) and info copied one level deep: what asdict() gave once its deep copy
        # of info was replaced by this one, without that deep copy (section forces' nested lists: 0.5 of a
        # default-grid geometry's 10 CPU-s)
        out = {f.name: getattr(self, f.name) for f in fields(self)}
        out["info"] = dict(self.info)
        return out


@dataclass
class FEResult:
    """What one finite-element solve returns (the whole body: both spheres and the bond).

    ``stiffness`` (in ``stiffness_unit``) is the load's stiffness per unit
    relative motion of the two sections, ``stiffness_normalised`` the same over
    :func:`stiffness_scale`.  For the normal load, ``normal_force_N`` is the
    magnitude of the compressive force that holds the two loaded sections at
    overlap ``h`` and ``stiffness = stiffness_N_per_m = F/h``; the other loads
    leave the force fields NaN and out of :meth:`as_dict`, and bending and
    shear add ``lateral_stiffness_matrix``
    (:func:`bondcontact.fem.lateral.lateral_matrix`).
    ``estimated_rel_error`` is the estimated relative error of the force
    (:func:`bondcontact.fem.refinement.estimate`; for the other loads of the stiffness), and the values are
    those of the finest mesh solved, not the extrapolated ones.  ``midplane_force_N``
    is the independent reaction that balances it: the mid-plane's in the
    mirror-symmetric models, the other loaded section's in the full-pair models
    (``axisymmetric_pair``, ``3d_pair``).  ``levels`` are
    :meth:`Level.as_dict` records, the same keys for every model; ``timings``
    has ``mesh_s``, ``assemble_s``, ``solve_s`` and ``cpu_s``.
    """

    model: str
    normal_force_N: float
    normal_force_normalised: float  # Fn / (Ep Rp^2)
    stiffness_N_per_m: float
    estimated_rel_error: float
    ndofs: int
    wall_time_s: float
    extrapolated_force_N: float = math.nan
    observed_order: float = math.nan
    gci: float = math.nan
    midplane_force_N: float = math.nan
    loaded_section: str = "free"
    kinematics: str = "linear"
    element_order: int = 2
    mesh_scale: float = math.nan
    converged: bool = True
    model_choice: str = ""
    levels: list[dict] = field(default_factory=list)
    timings: dict = field(default_factory=dict)
    case: dict = field(default_factory=dict)
    load: str = "normal"
    stiffness: float = math.nan
    stiffness_unit: str = "N/m"
    stiffness_normalised: float = math.nan
    extrapolated_stiffness: float = math.nan
    midplane_stiffness: float = math.nan
    lateral_stiffness_matrix: dict | None = None

    def as_dict(self) -> dict:
        out = asdict(self)
        if self.load != "normal":
            for key in NORMAL_ONLY_KEYS:
                out.pop(key)
        if self.lateral_stiffness_matrix is None:
            out.pop("lateral_stiffness_matrix")
        return out


class ConvergenceError(RuntimeError):
    """Refinement stopped (a level or dof budget) before the answer met ``rtol``.

    The message names the case, the error reached and the limit hit;
    ``result`` is the :class:`FEResult` of the levels solved (``converged=False``).
    """

    def __init__(self, message: str, result: FEResult):
        super().__init__(message)
        self.result = result
