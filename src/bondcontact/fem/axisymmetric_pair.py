r"""Axisymmetric linear elasticity of the FULL bonded pair: two spheres of any size and material, the whole bond.

The mesh is :mod:`bondcontact.fem.mesh2d_pair` (no mid-plane symmetry); the
form, element and quadrature are the half model's
(:mod:`bondcontact.fem.axisymmetric`), with one material per subdomain:
``sphere_i`` :math:`(E_i, \nu_i)`, ``sphere_j`` :math:`(E_j, \nu_j)`, ``bond``
:math:`(E_b, \nu_b)`.

Boundary conditions, all on named boundaries: the loaded (equatorial)
sections move toward each other along the axis, :math:`u_z = +u_i` on
``loaded_i`` and :math:`u_z = -u_j` on ``loaded_j``, with :math:`u_r` free (a
frictionless platen) or clamped; :math:`u_r = 0` on the ``axis``.  The overlap
is :math:`h = u_i + u_j` (Eq. 5).  By default each section moves by
:math:`h/2` (so an equal pair has exactly the half model's conditions,
mirrored); a common rigid translation of both sections changes no stress, so
the force does not depend on how :math:`h` is split (tests/test_pair.py
checks :math:`u_i = 0` and :math:`u_j = 0` to round-off).

The force is the reaction on ``loaded_j`` (the force holding sphere j at its
position); the reaction on ``loaded_i``, equal and opposite at equilibrium, is
the independent ``check_value`` of each level.  :func:`solve` refines with the
one loop of :mod:`bondcontact.fem.refinement`.
"""

from __future__ import annotations

import time

import numpy as np

from ..case import BondedPair
from .axisymmetric import AssembledLevel, assemble, full_basis, geometry, lame
from .condensed import condense, functional
from .linalg import Constrained
from .mesh2d import AxisymmetricMesh, MeshSizes
from .mesh2d_pair import mesh_pair_model
from .mesh_reuse import sweep_mesh
from .reduced import reduced_info
from .result import LOADED_SECTIONS, FEResult, Level, check_choice

__all__ = ["materials", "dirichlet", "build_level", "solve_assembled", "solve_mesh", "level_of", "solve_level", "solve",
           "solve_moduli", "solve_cases"]


def materials(case: BondedPair) -> dict[str, tuple[float, float]]:
    """``(E, nu)`` of each subdomain of the full-pair mesh."""
    return {"sphere_i": (case.Ei, case.poisson), "sphere_j": (case.Ej, case.partner_poisson),
            "bond": (case.Eb, case.poisson_bond)}


def dirichlet(basis, loaded_section: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Prescribed dofs of the normal load: (all of them, u_z on ``loaded_i``, u_z on ``loaded_j``).

    u_z on both loaded sections, u_r on ``axis``, and u_r on the loaded
    sections too when they are clamped.
    """
    loaded = {k: basis.get_dofs(f"loaded_{k}") for k in "ij"}
    zi, zj = loaded["i"].all("u^2"), loaded["j"].all("u^2")
    fixed = [zi, zj, basis.get_dofs("axis").all("u^1")]
    if loaded_section == "clamped":
        fixed += [loaded["i"].all("u^1"), loaded["j"].all("u^1")]
    return np.unique(np.concatenate(fixed)), zi, zj


def build_level(case: BondedPair, mesh_scale: float, element_order: int = 2, loaded_section: str = "free",
                sizes: MeshSizes = MeshSizes(), am: AxisymmetricMesh | None = None) -> AssembledLevel:
    """Mesh (unless ``am`` is given) and assemble one full-pair level per material at unit modulus, with its
    constraints: what every modulus on this geometry reuses (:func:`solve_moduli`).  The half model's
    :class:`~bondcontact.fem.axisymmetric.Stiffness` and solver; ``loaded_z`` is ``loaded_j`` (the force's
    section), ``mid_z`` ``loaded_i`` (the check's)."""
    check_choice("loaded_section", loaded_section, LOADED_SECTIONS)
    if am is None:
        am = sweep_mesh(mesh_pair_model, geometry(case), case, mesh_scale, element_order, sizes,
                        loaded_section == "clamped")  # shared with the geometry's other loads (fem.mesh_reuse)
    stiffness = assemble(am.mesh, {name: nu for name, (_, nu) in materials(case).items()}, am.element_order)
    D, zi, zj = dirichlet(stiffness.basis, loaded_section)
    edofs, subdomains = stiffness.basis.element_dofs, {name: am.mesh.subdomains[name] for name in stiffness.poissons}
    n = stiffness.pattern.n
    return AssembledLevel(am, stiffness, Constrained(stiffness.pattern, D), zj, zi, condense=lambda: condense(
        stiffness.pattern, stiffness.parts, edofs, subdomains, D,
        {"loaded_j": functional(n, zj), "loaded_i": functional(n, zi)}, lame))


def _forces(level: AssembledLevel, case_or_moduli, u_i: float, u_j: float):
    """``(force, check_force, x, t_solve)`` of the sections moved by ``u_i`` (up) and ``u_j`` (down): the force
    on ``loaded_j`` and, the check, on ``loaded_i``; on a reduced level the force is the energy's."""
    t0 = time.perf_counter()
    mats = materials(case_or_moduli) if isinstance(case_or_moduli, BondedPair) else case_or_moduli
    moduli, poissons = {name: E for name, (E, _) in mats.items()}, {name: nu for name, (_, nu) in mats.items()}
    if level.condensed is not None:  # a sweep's condensed level (bondcontact.fem.condensed): the reactions only
        out = level.condensed.reactions(moduli, poissons, {"loaded_i": u_i, "loaded_j": -u_j})
        return -out["loaded_j"], out["loaded_i"], None, time.perf_counter() - t0
    x = np.zeros(level.stiffness.pattern.n)
    zj, zi = level.loaded_z, level.mid_z
    x[zi], x[zj] = u_i, -u_j
    if level.reduced is None:
        x, reaction = level.constrained.solve(level.stiffness.data(moduli, poissons), x)
        return -float(np.sum(reaction[zj])), float(np.sum(reaction[zi])), x, time.perf_counter() - t0
    x, reaction = level.reduced.solve_many(level.stiffness.coefficients(moduli, poissons), [x])[0]
    f_j, f_i = -float(np.sum(reaction[zj])), float(np.sum(reaction[zi]))
    # a reduced solution is in equilibrium only to its certified residual: one section's reaction is linear
    # in its error, the energy's force (x^T K x = u_i F_i + u_j F_j) quadratic (bondcontact.fem.reduced)
    return (u_i * f_i + u_j * f_j) / (u_i + u_j), f_i, x, time.perf_counter() - t0


def solve_assembled(level: AssembledLevel, reused: bool, case: BondedPair, mesh_scale: float, element_order: int):
    """``(Level, x)``: the moduli of ``case`` solved on an assembled full-pair ``level`` (each section moved by h/2)."""
    am = level.mesh
    force, check_force, x, t_sol = _forces(level, case, case.u, case.u)
    out = Level(mesh_scale=mesh_scale, element_order=element_order, ndofs=int(level.stiffness.pattern.n),
                value=force, check_value=check_force, min_scaled_jacobian=am.min_scaled_jacobian,
                t_mesh_s=0.0 if reused else am.meshing_time_s,
                t_assemble_s=0.0 if reused else level.stiffness.t_assemble_s, t_solve_s=t_sol,
                info={**am.counts, "reused": reused, **reduced_info(level.reduced)})
    return out, x


def solve_mesh(mesh, materials: dict[str, tuple[float, float]], u_i: float, u_j: float, element_order: int = 2,
               loaded_section: str = "free"):
    """Solve the normal load on a full-pair mesh; sections moved by ``u_i`` (up) and ``u_j`` (down).

    Returns ``(force, check_force, basis, x, t_assemble, t_solve)``: the
    compressive force from the reactions on ``loaded_j`` and on ``loaded_i``
    (N, whole body of revolution).
    """
    check_choice("loaded_section", loaded_section, LOADED_SECTIONS)
    stiffness = assemble(mesh, {name: nu for name, (_, nu) in materials.items()}, element_order)
    D, zi, zj = dirichlet(stiffness.basis, loaded_section)
    level = AssembledLevel(None, stiffness, Constrained(stiffness.pattern, D), zj, zi)
    force, check_force, x, t_sol = _forces(level, materials, u_i, u_j)
    return force, check_force, full_basis(stiffness.basis), x, stiffness.t_assemble_s, t_sol


def level_of(case: BondedPair, am: AxisymmetricMesh, loaded_section: str = "free", return_fields: bool = False):
    """Solve the normal load of ``case`` on the full-pair mesh ``am`` (each section moved by h/2): a Level."""
    level = build_level(case, am.mesh_scale, am.element_order, loaded_section, am=am)
    basis = full_basis(level.stiffness.basis) if return_fields else None
    out, x = solve_assembled(level, False, case, am.mesh_scale, am.element_order)
    return (out, basis, x) if return_fields else out


def solve_level(
    case: BondedPair,
    mesh_scale: float = 1.0,
    element_order: int = 2,
    loaded_section: str = "free",
    sizes: MeshSizes = MeshSizes(),
    return_fields: bool = False,
):
    """Mesh, assemble and solve one level of the full pair; a :class:`~bondcontact.fem.result.Level`."""
    check_choice("loaded_section", loaded_section, LOADED_SECTIONS)
    am = mesh_pair_model(case, mesh_scale, element_order, sizes, grade_loaded_edge=(loaded_section == "clamped"))
    return level_of(case, am, loaded_section, return_fields)


def solve(case: BondedPair, rtol: float = 1e-3, **options) -> FEResult:
    """Refine the full pair until the estimated relative error of the force is below ``rtol``.

    The half model's ladder and acceptance rule and the same options
    (:func:`bondcontact.fem.axisymmetric.solve`), with this module's
    :func:`solve_level`; ``ConvergenceError`` if the budget runs out first.
    """
    from .axisymmetric import solve as solve_ladder

    return solve_ladder(case, rtol, level=solve_level, model="axisymmetric_pair", **options)


def solve_cases(cases, rtol: float = 1e-3, **options) -> list:
    """:func:`solve` each of ``cases`` (one geometry; any moduli and Poisson ratios) on mesh levels they share,
    with the half model's sweep (:func:`bondcontact.fem.axisymmetric.solve_cases`)."""
    from .axisymmetric import solve_cases as sweep

    return sweep(cases, rtol, build=build_level, solve_on=solve_assembled, model="axisymmetric_pair", **options)


def solve_moduli(case: BondedPair, modulus_ratios, rtol: float = 1e-3, **options) -> list:
    """:func:`solve` at each Ep/Eb of ``modulus_ratios`` on mesh levels they share: each level of the full pair
    is meshed and assembled once (:func:`build_level`) and solved for every modulus still refining, with the
    half model's sweep (:func:`bondcontact.fem.axisymmetric.solve_moduli`, the same options); each result is
    what :func:`solve` gives alone, bit for bit (tests/test_pair.py), except on the levels the sweep solves in a
    certified reduced basis (:mod:`bondcontact.fem.reduced`)."""
    from .axisymmetric import solve_moduli as sweep

    return sweep(case, modulus_ratios, rtol, build=build_level, solve_on=solve_assembled, model="axisymmetric_pair",
                 **options)
