"""The full-pair models (both spheres, whole bond, no mid-plane symmetry) for spheres of different size and material.

Checks: on a mirrored mesh the full pair of an equal pair IS the half model (round-off); on its own gmsh
mesh it agrees within the two error estimates; the split of the overlap between the two sections does not
matter; swapping i and j leaves the stiffness unchanged; an almost-equal pair is continuous with the equal
one; the 3D quarter model of an unequal pair agrees with the axisymmetric one within its estimate; model
"auto" says which model and why; a pair the meshes cannot take is refused before any mesh.
"""

from dataclasses import replace

import numpy as np
import pytest

from bondcontact.case import BondedPair, ParameterError
from bondcontact.fem import axisymmetric as half
from bondcontact.fem import axisymmetric_pair as full
from bondcontact.fem import mesh2d_pair, reduced, solid3d
from bondcontact.fem.mesh2d import mesh_half_model
from bondcontact.fem.models import resolve_model, solve_case
from bondcontact.fem.refinement import estimate

#: An unequal pair: j twice as large and half as stiff as i, another Poisson's ratio.
UNEQUAL = BondedPair(bond_radius_ratio=0.5, modulus_ratio=2.0, partner_radius_ratio=2.0, partner_modulus_ratio=0.5,
                     partner_poisson=0.3)


@pytest.mark.parametrize("lam, order", [(0.6, 2), (1.0, 2), (0.3, 1)])
def test_full_pair_on_the_mirrored_mesh_is_the_half_model(lam, order):
    # The same mesh, mirrored: the full pair's equations are the half model's twice over (mirror symmetry
    # makes u_z = 0 on the mid-plane), so the forces agree to round-off (measured 1e-15 to 1e-14 relative).
    # lambda = 1 is the zero-angle cusp at the equator; P1 checks the other element.
    case = BondedPair(lam, 2.0)
    am = mesh_half_model(case, 1.0, order)
    h = half.solve_level(case, 1.0, order)
    f = full.level_of(case, mesh2d_pair.mirror_half_mesh(am))
    assert f.ndofs == 2 * h.ndofs - 2 * np.count_nonzero(am.mesh.doflocs[1] == 0.0)
    assert f.value == pytest.approx(h.value, rel=1e-12)
    assert f.check_value == pytest.approx(h.value, rel=1e-12)  # the other section's reaction


@pytest.fixture(scope="module")
def equal_pair_solves():
    case = BondedPair(0.6, 2.0)
    return half.solve(case, rtol=1e-3), full.solve(case, rtol=1e-3)


def test_full_pair_of_an_equal_pair_matches_the_half_model_within_the_estimates(equal_pair_solves):
    # Own gmsh meshes of the whole pair (near-mirror, not mirrored): the two converged forces must be
    # within the sum of their estimated errors (measured: 2.9e-6 apart, estimates ~2e-4 each).
    h, f = equal_pair_solves
    assert f.model == "axisymmetric_pair" and h.model == "axisymmetric"
    assert abs(f.normal_force_N / h.normal_force_N - 1) <= f.estimated_rel_error + h.estimated_rel_error
    assert f.midplane_force_N == pytest.approx(f.normal_force_N, rel=1e-9)  # equilibrium of the two sections


def test_how_the_overlap_is_split_does_not_matter():
    # A common rigid translation of both sections strains nothing: moving only j, only i, or each by h/2
    # gives one force (to round-off; linear elasticity, the same mesh).
    am = mesh2d_pair.mesh_pair_model(UNEQUAL, 1.0)
    mats, h = full.materials(UNEQUAL), UNEQUAL.h
    forces = [full.solve_mesh(am.mesh, mats, u_i, h - u_i)[:2] for u_i in (0.5 * h, 0.0, h)]
    for f, check in forces:
        assert f == pytest.approx(forces[0][0], rel=1e-10)
        assert check == pytest.approx(f, rel=1e-9)


def test_unequal_pair_solves_converge_with_every_material_in_place():
    # Each subdomain gets its own (E, nu): the mesh has the three subdomains, and a stiffer partner
    # stiffens the pair (a monotone physical check, no tolerance).
    am = mesh2d_pair.mesh_pair_model(UNEQUAL, 2.0)
    assert set(am.mesh.subdomains) == {"sphere_i", "sphere_j", "bond"}
    assert {"loaded_i", "loaded_j", "axis", "free_i", "free_j", "interface_i", "interface_j",
            "bond_free"} == set(am.mesh.boundaries)
    soft = full.solve_level(UNEQUAL, 1.0).value
    stiff = full.solve_level(BondedPair(**{**UNEQUAL.as_dict(), "partner_modulus_ratio": 2.0}), 1.0).value
    assert stiff > soft


@pytest.fixture(scope="module")
def unequal_solve():
    """The unequal pair converged to 1e-3 (model auto: the axisymmetric full pair), for the next two tests."""
    return solve_case(UNEQUAL, rtol=1e-3)


def test_swapping_i_and_j_leaves_the_stiffness_unchanged(unequal_solve):
    # The same physical pair described from the other sphere (BondedPair.swapped): different meshes, one
    # stiffness, within the two estimates (measured 1e-5 apart, estimates ~2e-4).
    a = unequal_solve
    b = solve_case(UNEQUAL.swapped(), rtol=1e-3)
    assert a.model == b.model == "axisymmetric_pair"
    assert abs(b.stiffness_N_per_m / a.stiffness_N_per_m - 1) <= a.estimated_rel_error + b.estimated_rel_error
    # normalised outputs divide by the particle's Ei Ri^2, so they differ by Ej Rj^2 / (Ei Ri^2) = 2
    assert b.normal_force_normalised * 2.0 == pytest.approx(a.normal_force_normalised, rel=1e-3)


def test_an_almost_equal_pair_is_continuous_with_the_equal_pair(equal_pair_solves):
    # Rj/Ri and Ej/Ei -> 1: the full pair's stiffness approaches the half model's. The change from the
    # equal pair must scale with eps: at eps = 1e-3 it is at most twice eps/0.1 times the change at
    # eps = 0.1 (measured slope), plus the estimated errors.
    h, _ = equal_pair_solves

    def change(eps):
        r = solve_case(BondedPair(0.6, 2.0, partner_radius_ratio=1 + eps, partner_modulus_ratio=1 + eps), rtol=1e-3)
        assert r.model == "axisymmetric_pair"
        return r.normal_force_N / h.normal_force_N - 1, r.estimated_rel_error

    big, err_big = change(0.1)
    small, err_small = change(1e-3)
    assert abs(big) > 10 * (err_big + h.estimated_rel_error)  # the slope is resolved
    assert abs(small) <= 2 * abs(big) * 1e-2 + err_small + h.estimated_rel_error


def test_3d_quarter_model_of_an_unequal_pair_agrees_within_its_estimate(unequal_solve):
    # Symmetry planes x = 0 and y = 0 only, both spheres meshed (mesh3d.build_pair_mesh), 10-node tets on
    # mesh scales 2, 1.33, 0.89 (9k-52k dofs): the axisymmetric full pair (converged to 1e-3; its own estimate
    # is added) must lie within the 3D Richardson estimate of its finest level (measured: 3D off by 2.9e-3,
    # estimate 5.4e-3, observed order 2.1).
    ref = unequal_solve  # full.solve(UNEQUAL, rtol=1e-3), which model "auto" picks for it
    assert ref.model == "axisymmetric_pair"
    scales = (2.0, 2.0 / 1.5, 2.0 / 1.5**2)
    levels = [solid3d.solve_level_pair(UNEQUAL, s) for s in scales]
    est = estimate(scales, [lv.value for lv in levels])
    assert np.isfinite(est.order) and est.rel_error < 1e-2
    assert abs(levels[-1].value / ref.normal_force_N - 1) <= est.rel_error + ref.estimated_rel_error
    assert levels[-1].check_value == pytest.approx(levels[-1].value, rel=1e-6)  # the two sections balance


# Model choice and refusals ------------------------------------------------------------------------------


def test_auto_says_which_model_and_why():
    chosen, why = resolve_model("auto", BondedPair(0.5, 2.0))
    assert chosen == "axisymmetric" and "equal" in why and "half model" in why
    chosen, why = resolve_model("auto", UNEQUAL)
    assert chosen == "axisymmetric_pair" and "Rj/Ri=2" in why and "no mirror symmetry" in why
    assert resolve_model("auto", BondedPair(0.5, 2.0, partner_poisson=0.3))[0] == "axisymmetric_pair"
    assert resolve_model("axisymmetric_pair", BondedPair(0.5, 2.0))[0] == "axisymmetric_pair"


@pytest.mark.parametrize("model", ["axisymmetric", "3d"])
def test_mirror_models_refuse_an_unequal_pair(model):
    with pytest.raises(ParameterError, match=rf"model '{model}' meshes half of an equal pair .* use model "
                                             rf"'{model}_pair' or 'auto'"):
        solve_case(UNEQUAL, model=model)
    with pytest.raises(ParameterError, match="finite strain|nonlinear"):
        solve_case(UNEQUAL, kinematics="nonlinear")


@pytest.mark.parametrize("params, message", [
    ({"gap_ratio": 1e-4, "partner_radius_ratio": 2.0}, r"Lc/max\(Ri, Rj\) >= 0\.0001"),
    ({"bond_radius_ratio": 2e-3, "partner_radius_ratio": 0.4}, r"Rb/max\(Ri, Rj\) >= 0\.001"),
    ({"bond_radius_ratio": 2e-3, "partner_radius_ratio": 4.0}, r"Rb/max\(Ri, Rj\) >= 0\.001"),
])
def test_a_pair_the_meshes_cannot_take_is_refused_before_any_mesh(monkeypatch, params, message):
    # Each sphere is meshed with the half model's law in its own frame, so its limits (Lc/R >= 1e-4,
    # Rb/R >= 1e-3) hold for the larger sphere too; a bond wider than the smaller sphere cannot be asked
    # for (lambda = Rb/min(Ri, Rj) <= 1 in PARAMETERS).
    def no_mesh(*a, **k):
        raise AssertionError("meshing started")

    monkeypatch.setattr(mesh2d_pair, "gmsh_session", no_mesh)
    case = BondedPair(**{"bond_radius_ratio": 0.5, "modulus_ratio": 2.0, **params})
    with pytest.raises(ParameterError, match=message):
        solve_case(case)
    with pytest.raises(ParameterError, match=r"bond_radius_ratio = 1\.5 is outside its allowed range \(0, 1\]"):
        BondedPair(1.5, 2.0, partner_radius_ratio=2.0)


def test_a_pair_moduli_sweep_equals_single_solves(monkeypatch):
    # The full pair's sweep over Ep/Eb meshes and assembles each level once and solves every modulus on it
    # with the single solve's operations, so each result is the single solve's bit for bit (no tolerance).
    # Without the reduced basis of the large levels (tests/test_reduced.py checks that one within its bound).
    monkeypatch.setattr(reduced, "ENABLED", False)
    ratios = [0.5, 2.0, 5.0]
    swept = full.solve_moduli(UNEQUAL, ratios, rtol=1e-2)
    assert [lv["info"]["reused"] for lv in swept[1].levels] == [True] * len(swept[1].levels)
    for ratio, result in zip(ratios, swept):
        alone = full.solve(replace(UNEQUAL, modulus_ratio=ratio), rtol=1e-2)
        assert result.model == alone.model == "axisymmetric_pair"
        assert result.normal_force_N == alone.normal_force_N
        assert result.estimated_rel_error == alone.estimated_rel_error
        assert [lv["value"] for lv in result.levels] == [lv["value"] for lv in alone.levels]
    assert swept[0].normal_force_N != swept[1].normal_force_N  # the moduli did reach the solve


def test_the_stiffness_registry_sweeps_unequal_pairs_on_shared_levels():
    # loads.fe_stiffness_moduli of an unequal pair's normal load is the pair sweep: the same values as the
    # registry's case-by-case function (bit for bit, as above).
    from bondcontact.fem import loads

    ratios = [0.5, 2.0]
    many = loads.fe_stiffness_moduli(UNEQUAL, "normal", ratios, 1e-2)
    for ratio, got in zip(ratios, many):
        assert got == loads.fe_stiffness(replace(UNEQUAL, modulus_ratio=ratio), "normal", 1e-2)
