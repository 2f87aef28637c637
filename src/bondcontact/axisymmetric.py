r"""Axisymmetric linear elasticity of the bonded-sphere half model (scikit-fem).

Unknowns are :math:`(u_r, u_z)` on the :math:`(r, z)` section of
:mod:`bondcontact.geometry`.  The strain has four components,

.. math::  \varepsilon = (\partial_r u_r,\ \partial_z u_z,\ u_r / r,\
           \partial_z u_r + \partial_r u_z),

and the bilinear form :math:`\int 2\pi r\, \sigma(u) : \varepsilon(v)\, dr\, dz`
is the virtual work of the whole body of revolution, so nodal reactions are
whole-body forces.  Boundary conditions: :math:`u_z = 0` on the mid-plane (the
mirror symmetry), :math:`u_z = -u` on the loaded section with :math:`u_r`
free or clamped, :math:`u_r = 0` on the axis.  The normal force is the sum of
the prescribed dofs' reactions, and is cross-checked against the mid-plane's.

:func:`solve` refines the mesh by a constant ratio until the Richardson
estimate of the force's relative error is below ``rtol``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from .case import BondedPair, ParameterError, check
from .fe import FEResult
from .geometry import MAX_MESH_SCALE, AxisymmetricMesh, MeshError, MeshSizes, mesh_half_model

__all__ = ["axisymmetric_elasticity", "LevelResult", "solve_mesh", "solve_level", "solve", "richardson",
           "SAFETY_FACTOR", "MAX_DOFS", "ConvergenceError"]


def lame(E: float, nu: float) -> tuple[float, float]:
    """Lamé parameters (lambda, mu) of an isotropic material."""
    return E * nu / ((1.0 + nu) * (1.0 - 2.0 * nu)), E / (2.0 * (1.0 + nu))


def axisymmetric_elasticity(E: float, nu: float):
    """The bilinear form of axisymmetric linear elasticity, weighted by 2*pi*r."""
    from skfem import BilinearForm

    lam, mu = lame(E, nu)

    def strain(w, r):
        return (w.grad[0][0], w.grad[1][1], w[0] / r, w.grad[0][1] + w.grad[1][0])

    @BilinearForm
    def form(u, v, p):
        r = p.x[0]
        err, ezz, ett, grz = strain(u, r)
        vrr, vzz, vtt, vrz = strain(v, r)
        tr = err + ezz + ett
        work = (lam * tr + 2 * mu * err) * vrr + (lam * tr + 2 * mu * ezz) * vzz \
            + (lam * tr + 2 * mu * ett) * vtt + mu * grz * vrz
        return 2.0 * np.pi * r * work

    return form


@dataclass
class LevelResult:
    """One mesh level: the force and what it cost."""

    mesh_scale: float
    element_order: int
    ndofs: int
    force: float  # N, from the loaded section's reactions
    midplane_force: float  # N, from the mid-plane's reactions
    min_scaled_jacobian: float
    t_mesh: float
    t_assemble: float
    t_solve: float

    @property
    def wall_time(self) -> float:
        return self.t_mesh + self.t_assemble + self.t_solve

    def as_dict(self) -> dict:
        return {
            "mesh_scale": self.mesh_scale, "element_order": self.element_order, "ndofs": self.ndofs,
            "force_N": self.force, "midplane_force_N": self.midplane_force,
            "min_scaled_jacobian": self.min_scaled_jacobian,
            "t_mesh_s": self.t_mesh, "t_assemble_s": self.t_assemble, "t_solve_s": self.t_solve,
        }


def _check_jacobians(basis, label: str) -> None:
    """Refuse an element whose isoparametric Jacobian is non-positive at a quadrature point."""
    det = basis.mapping.detDF(basis.X)
    if not np.all(det > 0):
        bad = int(np.count_nonzero(np.any(det <= 0, axis=1)))
        raise MeshError(f"{bad} element(s) with a non-positive Jacobian in the {label}")


def solve_mesh(mesh, materials: dict[str, tuple[float, float]], u: float, element_order: int = 2,
               loaded_section: str = "free"):
    """Solve the displacement problem on a mesh with named subdomains and boundaries.

    ``materials`` maps subdomain names to ``(E, nu)``.  The boundaries
    ``loaded`` (u_z = -u), ``midplane`` (u_z = 0) and ``axis`` (u_r = 0) must
    exist.  Returns ``(force, midplane_force, basis, x, t_assemble, t_solve)``
    with forces in N (whole body of revolution).
    """
    from skfem import Basis, ElementTriP1, ElementTriP2, ElementVector, condense, solve as sk_solve

    if loaded_section not in ("free", "clamped"):
        raise ParameterError(f"loaded_section must be 'free' or 'clamped', got {loaded_section!r}")
    t0 = time.perf_counter()
    element = ElementVector(ElementTriP2() if element_order == 2 else ElementTriP1())
    intorder = 2 * element_order + 1
    basis = Basis(mesh, element, intorder=intorder)
    K = None
    for name, (E, nu) in materials.items():
        sub = Basis(mesh, element, intorder=intorder, elements=mesh.subdomains[name])
        _check_jacobians(sub, name)
        Ki = axisymmetric_elasticity(E, nu).assemble(sub)
        K = Ki if K is None else K + Ki
    K = K.tocsr()
    t1 = time.perf_counter()

    loaded = basis.get_dofs("loaded")
    loaded_z = loaded.all("u^2")
    mid_z = basis.get_dofs("midplane").all("u^2")
    fixed = [loaded_z, mid_z, basis.get_dofs("axis").all("u^1")]
    if loaded_section == "clamped":
        fixed.append(loaded.all("u^1"))
    x = np.zeros(K.shape[0])
    x[loaded_z] = -u
    x = sk_solve(*condense(K, np.zeros_like(x), x=x, D=np.unique(np.concatenate(fixed))))
    t2 = time.perf_counter()
    reaction = K @ x
    force = -float(np.sum(reaction[loaded_z]))
    midplane_force = float(np.sum(reaction[mid_z]))
    return force, midplane_force, basis, x, t1 - t0, t2 - t1


def solve_level(
    case: BondedPair,
    mesh_scale: float = 1.0,
    element_order: int = 2,
    loaded_section: str = "free",
    sizes: MeshSizes = MeshSizes(),
    return_fields: bool = False,
):
    """Mesh, assemble and solve one level; return a :class:`LevelResult` (and the basis and solution if asked)."""
    if loaded_section not in ("free", "clamped"):
        raise ParameterError(f"loaded_section must be 'free' or 'clamped', got {loaded_section!r}")
    am: AxisymmetricMesh = mesh_half_model(
        case, mesh_scale, element_order, sizes, grade_loaded_edge=(loaded_section == "clamped")
    )
    materials = {"sphere": (case.Ep, case.poisson), "bond": (case.Eb, case.poisson_bond)}
    force, midplane_force, basis, x, t_asm, t_sol = solve_mesh(
        am.mesh, materials, case.u, element_order, loaded_section
    )
    level = LevelResult(mesh_scale, element_order, int(basis.N), force, midplane_force,
                        am.min_scaled_jacobian, am.meshing_time_s, t_asm, t_sol)
    if return_fields:
        return level, basis, x
    return level


#: Factor on the Richardson estimate of the error (Roache's conservative value).
#: On a panel of cases (lambda 0.05-1, Ep/Eb 0.2-5) the true error of the finest
#: of three levels was at most 2.7 times the raw Richardson estimate
#: (tests/test_axisymmetric.py::test_error_estimate_is_conservative).
SAFETY_FACTOR = 3.0


def richardson(forces: list[float], ratio: float, safety: float = SAFETY_FACTOR) -> tuple[float, float, float]:
    """Extrapolate the last three forces of a sequence refined by ``ratio`` (< 1) in mesh size.

    Returns ``(extrapolated, observed_order, estimated_relative_error_of_last)``,
    the error being ``safety`` times the distance to the extrapolated value.
    When the differences are not monotone (the asymptotic range is not reached)
    the order is NaN and the error is estimated by the last difference.
    """
    f0, f1, f2 = forces[-3:]
    d1, d2 = f1 - f0, f2 - f1
    if d2 == 0.0:
        return f2, math.inf, 0.0
    if d1 == 0.0 or d1 * d2 < 0.0 or abs(d2) >= abs(d1):
        return f2, math.nan, abs(d2) / abs(f2)
    order = math.log(abs(d1 / d2)) / math.log(1.0 / ratio)
    extrapolated = f2 + d2 / (ratio ** -order - 1.0)
    return extrapolated, order, safety * abs(f2 - extrapolated) / abs(extrapolated)


#: Refinement stops before a level predicted (from the growth between the last two levels) to pass this
#: many dofs. With the direct solver a level of 430k P2 dofs took 45 s, one of 580k 4 min and 4 GB
#: (2 cores; lambda = 1, Ep/Eb = 1e-3, Lc/Rp = 0.001, the case that hits it: results/tables/extremes.md).
MAX_DOFS = 500_000


class ConvergenceError(RuntimeError):
    """:func:`solve` stopped refining (``max_levels`` or ``max_dofs``) before the force met ``rtol``.

    The message names the case, the error reached and the limit hit; ``result``
    is the :class:`~bondcontact.fe.FEResult` of the levels solved (``converged=False``).
    """

    def __init__(self, message: str, result: FEResult):
        super().__init__(message)
        self.result = result


def solve(
    case: BondedPair,
    rtol: float = 1e-3,
    loaded_section: str = "free",
    element_order: int = 2,
    mesh_scale: float | None = None,
    ratio: float = 0.5,
    max_levels: int = 7,
    sizes: MeshSizes = MeshSizes(),
    max_dofs: int = MAX_DOFS,
    allow_unconverged: bool = False,
) -> FEResult:
    """Refine until the estimated relative error of the force is below ``rtol``.

    Mesh levels have scales ``s0, s0*ratio, s0*ratio**2, ...``; after three
    levels the error of the finest force is estimated by Richardson
    extrapolation with the observed order.  The reported force is the finest
    level's (not the extrapolated value, which is reported beside it).
    A level is accepted when that estimate and the change of the force from
    the level before are both below ``rtol``.
    Refinement stops after ``max_levels`` levels, or before a level predicted
    to pass ``max_dofs``; if the force is then not accepted,
    :class:`ConvergenceError` is raised naming the limit (with
    ``allow_unconverged=True`` the result is returned with ``converged=False``).
    """
    rtol = check("rtol", rtol)
    start, cpu_start = time.perf_counter(), time.process_time()
    s = MAX_MESH_SCALE if mesh_scale is None else float(mesh_scale)
    levels: list[LevelResult] = []
    extrapolated, order, err, change = math.nan, math.nan, math.inf, math.inf
    limit = f"max_levels={max_levels}"
    while len(levels) < max_levels:
        if len(levels) >= 2 and (predicted := levels[-1].ndofs ** 2 / levels[-2].ndofs) > max_dofs:
            limit = f"max_dofs={max_dofs} (the next level, mesh_scale {s:g}, would have about {predicted:.2g} dofs)"
            break
        levels.append(solve_level(case, s, element_order, loaded_section, sizes))
        s *= ratio
        if len(levels) >= 2:
            change = abs(levels[-1].force / levels[-2].force - 1)
        if len(levels) >= 3:
            extrapolated, order, err = richardson([lv.force for lv in levels], ratio)
            # The estimate trusts the order observed on the last three levels; at extreme moduli the coarse
            # levels are not yet asymptotic (Rb/Rp = 0.6, Ep/Eb = 1e-3: orders 3.4, 1.1, 1.7, 2.2 on successive
            # triples, and the first claimed 7.3e-4 for a true 1.6e-3). So also require the last refinement to
            # have moved the force by less than rtol, the remaining error of any order >= 1.
            if err <= rtol and change <= rtol:
                break
    finest = levels[-1]
    F = finest.force
    scale = case.Ep * case.Rp**2
    timings = {
        "mesh_s": sum(lv.t_mesh for lv in levels),
        "assemble_s": sum(lv.t_assemble for lv in levels),
        "solve_s": sum(lv.t_solve for lv in levels),
        "cpu_s": time.process_time() - cpu_start,  # robust to other load on a shared machine
    }
    result = FEResult(
        model="axisymmetric",
        normal_force_N=F,
        normal_force_normalised=F / scale,
        stiffness_N_per_m=F / case.h,
        estimated_rel_error=err,
        ndofs=finest.ndofs,
        wall_time_s=time.perf_counter() - start,
        extrapolated_force_N=extrapolated,
        observed_order=order,
        midplane_force_N=finest.midplane_force,
        loaded_section=loaded_section,
        element_order=element_order,
        mesh_scale=finest.mesh_scale,
        converged=bool(err <= rtol and change <= rtol),
        levels=[lv.as_dict() for lv in levels],
        timings=timings,
        case=case.as_dict(),
    )
    if not result.converged and not allow_unconverged:
        raise ConvergenceError(
            f"the axisymmetric FE force did not converge to rtol={rtol:g} for {case.label()}: estimated relative "
            f"error {err:.2g}, last refinement changed it by {change:.2g}, after {len(levels)} mesh levels (finest "
            f"mesh_scale {finest.mesh_scale:g}, {finest.ndofs} dofs); refinement stopped by {limit}. Loosen rtol "
            "or raise that limit.",
            result,
        )
    return result
