"""Checks of the 3D one-eighth model (bondcontact.fem.solid3d) against closed forms and itself."""

import math

import numpy as np
import pytest
from skfem import Basis, ElementTetP1, ElementTetP2, ElementVector, MeshTet1, MeshTet2, asm, condense
from skfem import solve as skfem_solve
from skfem.models.elasticity import lame_parameters, linear_elasticity

from bondcontact.fem import mesh3d, solid3d
from bondcontact.fem.linalg import SolverError
from bondcontact.fem.mesher import MeshError, check_jacobians
from bondcontact.fem.refinement import SAFETY_FACTOR
from bondcontact.fem.result import ConvergenceError
from bondcontact.case import BondedPair, ParameterError
from bondcontact.fem.models import solve_case

#: The issue's convergence case: lambda = 0.6, Ep/Eb = 2, nu = 0.25, Lc/Rp = 0.07, h/Rp = 0.04.
CASE = BondedPair(bond_radius_ratio=0.6, modulus_ratio=2.0)
#: Its force F/(Ep Rp^2) from the axisymmetric model, an independent discretisation of the same continuum
#: problem: P2 levels at mesh scales 0.5, 0.25, 0.125 extrapolate to 0.02560031 (order 2.56, raw Richardson
#: error 1.3e-6) and the level at 0.0625 (220k dofs) gives 0.02560032 (tests/test_axisymmetric.py). Its
#: uncertainty, ~2e-6 relative, is below 1 % of every 3D error compared with it here (>= 3.4e-4).
AXISYMMETRIC_REFERENCE = 0.0256003


def cylinder_force(case: BondedPair) -> float:
    """Rb = Rp, Ep = Eb: sphere + bond is a cylinder of half-height Rp + Lc/2 in uniaxial stress."""
    return case.Ep * math.pi * case.Rp**2 * case.u / (case.Rp + 0.5 * case.Lc)


@pytest.fixture
def p2_levels(solid3d_p2_ladder):
    """P2 solves of CASE at mesh scales 2.25, 1.5, 1.0 (6k to 29k dofs): tests/conftest.py, shared with
    tests/test_crosscheck.py."""
    assert solid3d_p2_ladder.case == CASE.as_dict()
    return solid3d_p2_ladder


# (a) closed forms at Rb = Rp, Ep = Eb ---------------------------------------


def test_patch_test_linear_field_is_exact():
    """Any linear displacement prescribed on the whole boundary is reproduced to round-off inside.

    P1 and curved P2 elements both contain linear fields; with the quadrature
    of mesh3d.INTORDER the discrete equations are then satisfied exactly, on
    the real Rb = Rp mesh with its straightened sliver elements.
    """
    case = BondedPair(bond_radius_ratio=1.0, modulus_ratio=1.0)
    grad = np.array([[0.3, 0.1, -0.2], [0.05, -0.4, 0.15], [0.2, 0.1, 0.25]]) * 1e-3
    for order in (1, 2):
        mesh = mesh3d.build_mesh(case, mesh_scale=2.0, element_order=order)
        basis = solid3d.vector_basis(mesh, order)
        K = asm(linear_elasticity(*lame_parameters(case.Ep, case.poisson)), basis)
        exact = np.zeros(basis.N)
        for c, ix in enumerate(basis.split_indices()):
            exact[ix] = grad[c] @ basis.doflocs[:, ix] + 1e-6 * c
        x = skfem_solve(*condense(K, np.zeros(basis.N), x=exact, D=basis.get_dofs().all()))
        assert np.abs(x - exact).max() < 1e-12 * np.abs(exact).max()


@pytest.mark.parametrize("order, tol", [(1, 0.03), (2, 2e-4)])
def test_full_bond_equal_moduli_is_a_cylinder(order, tol):
    """F = E pi Rp^2 u / (Rp + Lc/2), up to the discretised geometry.

    The linear field is exact (patch test above), but the discrete lateral
    surface is not exactly vertical, so uniaxial stress is only approximately
    its solution.  P1: bounded by the chord sag of the far-field facets,
    (mesh_scale * far)^2 / 8 = 0.031 at mesh_scale 2 (observed 9.3e-3).  P2: by
    the chord sag of the straightened elements along the rim, (mesh_scale *
    corner)^2 / 8 = 2e-4 (observed 3.6e-5).
    """
    case = BondedPair(bond_radius_ratio=1.0, modulus_ratio=1.0)
    lev = solid3d.solve_level(case, mesh_scale=2.0, element_order=order)
    assert lev.value == pytest.approx(cylinder_force(case), rel=tol)
    assert lev.check_value == pytest.approx(lev.value, rel=1e-6)


def test_full_bond_sliver_meshes_and_is_untangled():
    """At Rb = Rp the bond ends in a zero-angle sliver at the equator; curving inverts some tets there."""
    case = BondedPair(bond_radius_ratio=1.0, modulus_ratio=2.0)
    mesh = mesh3d.build_mesh(case, mesh_scale=2.0, element_order=2)
    assert mesh.straightened > 0
    assert check_jacobians(mesh, mesh3d.INTORDER[2]) > 0


# (b) equilibrium -------------------------------------------------------------


@pytest.mark.parametrize("loaded_section", ["free", "clamped"])
def test_load_reaction_equals_midplane_reaction(loaded_section):
    """Only the loaded section and the mid-plane carry z reactions; they balance to solver tolerance (1e-8)."""
    lev = solid3d.solve_level(CASE, mesh_scale=2.0, loaded_section=loaded_section)
    assert lev.check_value == pytest.approx(lev.value, rel=1e-6)


def test_clamped_loaded_section_is_stiffer():
    free = solid3d.solve_level(CASE, mesh_scale=2.0, element_order=1)
    clamped = solid3d.solve_level(CASE, mesh_scale=2.0, element_order=1, loaded_section="clamped")
    assert clamped.value > free.value


# (c) convergence ---------------------------------------------------------------


@pytest.mark.xdist_group("solid3d_p2_ladder")  # one worker solves the shared ladder
def test_p2_forces_converge_to_the_reference(p2_levels):
    """The P2 ladder (mesh scales 2.25, 1.5, 1.0) against the axisymmetric reference, level by level.

    Measured: errors 2.04e-3, 7.9e-4, 3.4e-4 (local orders 2.34, 2.10); Richardson order 2.50, extrapolated
    value 7.8e-5 off, estimate 7.8e-4 = 2.3 x the true error.
    """
    ref = AXISYMMETRIC_REFERENCE * CASE.Ep * CASE.Rp**2
    forces = np.array([lev["value"] for lev in p2_levels.levels])
    errors = forces / ref - 1
    # displacement-driven and conforming: the FE force is over-stiff and falls toward the reference
    assert np.all(errors > 0) and np.all(np.diff(errors) < 0)
    # Order: at least that of the true error on the finest pair (so the extrapolation does not overshoot the
    # reference), at most 2p = 4, the force's order for P2 on a smooth solution (tests/test_convergence.py).
    true_order = math.log(errors[1] / errors[2]) / math.log(solid3d.REFINEMENT_RATIO)
    assert true_order <= p2_levels.observed_order <= 4.0
    extrapolated_error = p2_levels.extrapolated_force_N / ref - 1
    assert 0 <= extrapolated_error < errors[-1]  # between the finest level and the reference
    # The estimate (SAFETY_FACTOR times the Richardson distance) bounds the true error, and is at most
    # SAFETY_FACTOR times it, since that distance is at most the true error (no overshoot, above).
    assert errors[-1] <= p2_levels.estimated_rel_error <= SAFETY_FACTOR * errors[-1]


def test_p1_forces_fall_toward_the_reference_within_their_estimate():
    """4-node tetrahedra, mesh scales 1.35, 0.9, 0.6 (2.3k-14k dofs).

    The differences between these P1 levels grow (1.07e-4 then 1.37e-4 of Ep Rp^2: the non-nested meshes are
    not yet in the asymptotic range), so the estimate observes no order and falls back on the last difference,
    5.3e-3, which still bounds the true error, 4.7e-3. 1 % is where the accuracy study puts P1 near 10k dofs
    (1.07e-2 at 4.3k dofs, 6.4e-3 at 9.6k: results/tables/accuracy_vs_cost.csv).
    """
    res = solid3d.solve(CASE, rtol=1e-6, element_order=1, mesh_scale=0.6, levels=3, max_levels=3,
                        allow_unconverged=True)
    ref = AXISYMMETRIC_REFERENCE * CASE.Ep * CASE.Rp**2
    errors = np.array([lev["value"] for lev in res.levels]) / ref - 1
    assert np.all(errors > 0) and np.all(np.diff(errors) < 0)
    assert errors[-1] <= res.estimated_rel_error < 1e-2


@pytest.mark.xdist_group("solid3d_p2_ladder")  # one worker solves the shared ladder
def test_regression_coarse_p2_force(p2_levels):
    """Pinned, not verified: the force of the mesh-scale-1.0 level (29,301 dofs) as computed at commit 7d3d41e.

    Its error against the reference is 3.4e-4 (above). The solver's residual enters the force quadratically
    (solver_tol 1e-8 and 1e-11 give forces 2e-15 apart), so 1e-7 is room for round-off on another machine; a 1 %
    change of any mesh size moves the force by about 2.5 x 1 % x 3.4e-4 = 8e-6, eighty times that, and a change of
    boundary conditions or elements by far more.
    """
    assert p2_levels.levels[-1]["value"] / (CASE.Ep * CASE.Rp**2) == pytest.approx(0.025608907354, rel=1e-7)


@pytest.mark.parametrize("pair", [False, True], ids=["eighth", "pair quarter"])
@pytest.mark.parametrize("order", [1, 2])
def test_assembly_equals_scikit_fems_linear_elasticity_form(order, pair):
    """The batched element matrices (solid3d.element_stiffness) are scikit-fem's ``linear_elasticity`` form on
    the same basis: the same sums of the same products in another order, so equal to round-off (1e-13 of the
    largest entry: ~1e-16 is measured, a wrong index or coefficient is O(1))."""
    case = BondedPair(bond_radius_ratio=0.6, modulus_ratio=2.0, poisson=0.2, poisson_bond=0.35)
    mesh = (mesh3d.build_pair_mesh(case, 3.0, order) if pair else mesh3d.build_mesh(case, 3.0, order))
    materials = solid3d.subdomain_materials(case, pair)
    K = solid3d.assemble_stiffness(mesh, materials, order)
    reference = sum(asm(linear_elasticity(*lame_parameters(E, nu)),
                        solid3d.vector_basis(mesh, order, elements=mesh.subdomains[name]))
                    for name, (E, nu) in materials.items())
    assert len(materials) >= 2 and K.shape == reference.shape
    assert abs(K - reference).max() <= 1e-13 * abs(reference).max()


# (d) determinism -----------------------------------------------------------------


@pytest.mark.parametrize("order", [1, 2])
def test_meshing_is_deterministic(order):
    a = mesh3d.mesh_arrays(CASE, mesh_scale=2.0, element_order=order)
    b = mesh3d.mesh_arrays(CASE, mesh_scale=2.0, element_order=order)
    assert np.array_equal(a["nodes"], b["nodes"])
    for name in ("sphere", "bond"):
        assert np.array_equal(a["tets"][name], b["tets"][name])
    for name in a["tris"]:
        assert np.array_equal(a["tris"][name], b["tris"][name])


def test_physical_groups_are_the_named_surfaces():
    mesh = mesh3d.build_mesh(CASE, mesh_scale=2.0, element_order=1)
    p = mesh.p / CASE.Rp
    zc = 1.0 + 0.5 * CASE.gap_ratio
    assert set(mesh3d.PHYSICAL_GROUPS[2:]) <= set(mesh.boundaries)
    assert set(mesh.subdomains) == {"sphere", "bond"}
    on = {name: np.unique(mesh.facets[:, f]) for name, f in mesh.boundaries.items()}
    assert np.allclose(p[0, on["sym_x"]], 0) and np.allclose(p[1, on["sym_y"]], 0)
    assert np.allclose(p[2, on["loaded"]], zc) and np.allclose(p[2, on["midplane"]], 0)
    assert np.all(np.hypot(p[0, on["midplane"]], p[1, on["midplane"]]) <= CASE.bond_radius_ratio + 1e-9)


# (e) Jacobians -----------------------------------------------------------------


def two_tets(inverted: bool) -> MeshTet1:
    p = np.array([[0.0, 1.0, 0.0, 0.0, 1.0], [0.0, 0.0, 1.0, 0.0, 1.0], [0.0, 0.0, 0.0, 1.0, 1.0]])
    second = [1, 3, 2, 4] if inverted else [1, 2, 3, 4]
    return MeshTet1(p, np.array([[0, 1, 2, 3], second]).T)


def test_inverted_tet_is_rejected():
    assert check_jacobians(two_tets(inverted=False), 1) > 0
    with pytest.raises(MeshError, match="1 of 2 elements"):
        check_jacobians(two_tets(inverted=True), 1)


def test_curved_tet_folded_by_a_mid_edge_node_is_rejected():
    mesh = MeshTet2.from_mesh(two_tets(inverted=False))
    assert check_jacobians(mesh, 3) > 0
    edge = mesh.t2e[0, 0]  # edge (0, 1) of the first tet
    mesh.doflocs[:, mesh.dofs.edge_dofs[0, edge]] = [1.5, 0.0, 0.0]  # beyond vertex 1
    with pytest.raises(MeshError):
        check_jacobians(mesh, 3)


# API ---------------------------------------------------------------------------


def test_dof_cap_raises_naming_the_case_the_error_and_the_limit():
    # Levels at mesh scales 2.25 and 1.5 (5.7k dofs, so the second is predicted at 5.7k * 1.5 < max_dofs:
    # fem.refinement.predicted_dofs), then the next is predicted from the growth between the last two, n1^2 / n0,
    # past max_dofs: the 3D model raises
    # like every model, and allow_unconverged returns the same result flagged.
    with pytest.raises(ConvergenceError) as info:
        solve_case(CASE, rtol=1e-6, model="3d", mesh_scale=1.0, levels=3, max_dofs=10_000)
    res = info.value.result
    n = [lev["ndofs"] for lev in res.levels]
    assert len(n) == 2 and n[-1] ** 2 / n[-2] > 10_000
    msg = str(info.value)
    assert "the 3d FE force did not converge to rtol=1e-06" in msg and CASE.label() in msg
    assert f"estimated relative error {res.estimated_rel_error:.2g}" in msg
    assert "refinement stopped by max_dofs=10000 (the next level, mesh_scale 1, would have about" in msg
    flagged = solve_case(CASE, rtol=1e-6, model="3d", mesh_scale=1.0, levels=3, max_dofs=10_000,
                         allow_unconverged=True)
    assert flagged.model == "3d" and not flagged.converged and "3d: chosen explicitly" in flagged.model_choice
    assert res.normal_force_N == res.levels[-1]["value"]  # the finest level's force, not the extrapolated one
    assert flagged.normal_force_N == pytest.approx(res.normal_force_N, rel=1e-12)  # re-solved: 5e-15 apart


def test_unmet_solver_tolerance_raises():
    with pytest.raises(SolverError, match="relative residual"):
        solid3d.solve_level(CASE, mesh_scale=2.0, element_order=1, solver_tol=1e-30)


def test_bad_options_are_rejected():
    with pytest.raises(ParameterError):
        solid3d.solve_level(CASE, element_order=3)
    with pytest.raises(ParameterError):
        solid3d.solve_level(CASE, loaded_section="glued")
    with pytest.raises(ParameterError):
        solid3d.solve(CASE, levels=2)
    with pytest.raises(ParameterError, match="coarsest"):
        solid3d.solve(CASE, mesh_scale=3.0, levels=3)
