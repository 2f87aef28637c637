"""Torsion, bending and shear of the full pair (bondcontact.fem.fourier_pair) and of the 3D quarter of the pair.

Checks: on the half model's mirrored mesh the full pair IS the half model (round-off), every load and both
section conditions, the lateral matrix included; on its own mesh an equal pair agrees within the estimates;
swapping i and j leaves every stiffness unchanged (the couplings exchange); Rj -> Ri, Ej -> Ei is continuous
with the equal pair; the lateral matrix is symmetric with the pair's rigid motions as null vectors and the
section forces balance; the homogeneous cylinder's closed forms hold on the full pair; the 3D quarter model
(3d_pair) agrees within its estimate for an unequal pair, each load.
"""

import json
import math

import numpy as np
import pytest

from bondcontact.case import BondedPair
from bondcontact.fem import fourier, fourier_pair, mesh2d_pair, solid3d
from bondcontact.fem.axisymmetric_pair import materials
from bondcontact.fem.mesh2d import mesh_half_model
from bondcontact.fem.models import resolve_model, solve_case
from bondcontact.fem.refinement import estimate

#: An unequal pair: j twice as large and half as stiff as i, another Poisson's ratio (tests/test_pair.py's).
UNEQUAL = BondedPair(bond_radius_ratio=0.5, modulus_ratio=2.0, partner_radius_ratio=2.0, partner_modulus_ratio=0.5,
                     partner_poisson=0.3)
EQUAL = BondedPair(0.6, 2.0)
LATERAL = ("torsion", "bending", "shear")
#: the half model's ordering (upper = j, lower = i) in the full pair's (i, j)
TO_PAIR = [2, 3, 0, 1]


def half_materials(case):
    return {"sphere": (case.Ep, case.poisson), "bond": (case.Eb, case.poisson_bond)}


@pytest.mark.parametrize("section", ["free", "clamped"])
@pytest.mark.parametrize("load", LATERAL)
def test_full_pair_on_the_mirrored_mesh_is_the_half_model(load, section):
    # The same mesh mirrored (mesh2d_pair.mirror_half_mesh): the full pair's discrete problem has the mirror
    # (torsion, bending) or C2 (shear) symmetry the half model's mid-plane conditions impose, so stiffness,
    # lateral matrix, ks, kb and both couplings agree to round-off (measured <= 1e-12 relative; the free
    # bending pin sits at another node, where the reaction is zero too).
    grade = load == "shear" or (load == "bending" and section == "clamped")
    am = mesh_half_model(EQUAL, 1.0, 2, grade_loaded_edge=grade)
    also = () if load == "torsion" else ("shear", "bending")
    h = fourier.solve_mesh(am.mesh, half_materials(EQUAL), load, 2, section, also=also)
    full = mesh2d_pair.mirror_half_mesh(am).mesh
    also = () if load == "torsion" else ("lateral", "bending_free")
    f = fourier_pair.solve_mesh(full, materials(EQUAL), load, fourier_pair.centres(EQUAL), 2, section, also=also)
    assert f["stiffness"] == pytest.approx(h["stiffness"], rel=1e-11)
    assert f["check_stiffness"] == pytest.approx(h["stiffness"], rel=1e-11)
    if load == "torsion":
        return
    hl = fourier.lateral_summary(fourier.centre_height(EQUAL), h["classes"]["shear"]["forces"],
                                 h["classes"]["bending"]["forces"])
    fl = fourier_pair.lateral_summary(f["forces"]["lateral"], fourier_pair.centres(EQUAL),
                                      f["forces"]["bending_free"] if section == "free" else None)
    Kh = np.array(hl["matrix"])[np.ix_(TO_PAIR, TO_PAIR)]
    assert np.abs(np.array(fl["matrix"]) - Kh).max() < 1e-11 * np.abs(Kh).max()
    for key in ("ks", "kb"):
        assert fl[key] == pytest.approx(hl[key], rel=1e-11)
    assert fl["coupling_i"] == pytest.approx(hl["coupling"], rel=1e-11)
    assert fl["coupling_j"] == pytest.approx(hl["coupling"], rel=1e-11)


@pytest.fixture(scope="module")
def equal_half():
    """The equal pair on the half model, each load (the reference of the next two tests)."""
    return {load: solve_case(EQUAL, rtol=1e-3, load=load) for load in LATERAL}


@pytest.mark.parametrize("load", LATERAL)
def test_full_pair_of_an_equal_pair_matches_the_half_model_within_the_estimates(equal_half, load):
    # Own gmsh meshes of the whole pair (near-mirror, not mirrored): the converged stiffnesses must lie within
    # the sum of the two estimated errors (measured 1e-6 to 1e-5 apart, estimates ~1e-4 each).
    h = equal_half[load]
    f = solve_case(EQUAL, rtol=1e-3, load=load, model="axisymmetric_pair")
    assert (h.model, f.model) == ("axisymmetric", "axisymmetric_pair")
    assert abs(f.stiffness / h.stiffness - 1) <= f.estimated_rel_error + h.estimated_rel_error
    assert f.midplane_stiffness == pytest.approx(f.stiffness, rel=1e-9)  # the other section's reaction


@pytest.fixture(scope="module")
def unequal_results():
    return {(load, swapped): solve_case(UNEQUAL.swapped() if swapped else UNEQUAL, rtol=1e-3, load=load)
            for load in LATERAL for swapped in (False, True)}


@pytest.mark.parametrize("load", LATERAL)
def test_swapping_i_and_j_leaves_every_stiffness_unchanged(unequal_results, load):
    # The same physical pair described from the other sphere (BondedPair.swapped) is the pair turned over by a
    # 180-degree rotation about y: t -> -t, rotations about y and moments about y unchanged, i <-> j. So kt,
    # kb, ks are the same and coupling_i, coupling_j exchange; different meshes, so within the two estimates
    # (measured 2e-6 to 3e-5 apart, estimates 5e-5 to 5e-4).
    a, b = unequal_results[(load, False)], unequal_results[(load, True)]
    assert a.model == b.model == "axisymmetric_pair"
    tol = a.estimated_rel_error + b.estimated_rel_error
    assert abs(b.stiffness / a.stiffness - 1) <= tol
    # normalised by the particle's Ei Ri (Ei Ri^3): Ej Rj / (Ei Ri) = 1, Ej Rj^3 / (Ei Ri^3) = 4
    ratio = 1.0 if load == "shear" else 4.0
    assert b.stiffness_normalised * ratio == pytest.approx(a.stiffness_normalised, rel=2 * tol)
    if load != "torsion":
        la, lb = a.lateral_stiffness_matrix, b.lateral_stiffness_matrix
        assert abs(lb["coupling_i"] / la["coupling_j"] - 1) <= tol
        assert abs(lb["coupling_j"] / la["coupling_i"] - 1) <= tol
        assert abs(lb["ks"] / la["ks"] - 1) <= tol and abs(lb["kb"] / la["kb"] - 1) <= 2 * tol


@pytest.mark.parametrize("load", ["bending", "shear"])
def test_lateral_matrix_is_symmetric_with_the_rigid_motions_as_null_vectors(unequal_results, load):
    # Work-conjugate reactions make the rigid-section matrix symmetric (round-off); the pair's rigid translation
    # (1, 0, 1, 0) and rotation about the origin (z_i, 1, z_j, 1) are exact in the P2 isoparametric space, so
    # they are null vectors to round-off; equivalently the section forces balance, M_i + M_j = -d Q_j. The
    # matrix is positive semi-definite of rank 2 (lengths scaled by d to compare entries).
    lat = unequal_results[(load, False)].lateral_stiffness_matrix
    K = np.array(lat["matrix"])
    z_i, z_j = fourier_pair.centres(UNEQUAL)
    d = z_j - z_i
    assert lat["asymmetry"] < 1e-12 and np.abs(K - K.T).max() < 1e-12 * np.abs(K).max()
    assert max(lat["rigid_body_residual"].values()) < 1e-10
    assert lat["rigid_body_modes"]["rotation"] == pytest.approx([z_i, 1.0, z_j, 1.0], rel=1e-15)
    assert lat["coupling_i"] + lat["coupling_j"] == pytest.approx(-d * lat["ks"], rel=1e-9)
    assert lat["coupling"] == lat["coupling_i"]
    scaled = np.diag([d, 1, d, 1]) @ K @ np.diag([d, 1, d, 1])
    eig = np.linalg.eigvalsh(scaled)
    assert np.all(np.abs(eig[:2]) < 1e-9 * eig[-1]) and np.all(eig[2:] > 1e-4 * eig[-1])
    # an unequal pair's couplings differ (for an equal pair both are -z_c ks): the two centres are not alike
    assert abs(lat["coupling_i"] / lat["coupling_j"] - 1) > 0.1


def test_clamped_bending_of_an_unequal_pair_carries_a_shear_force():
    # With translations held the unequal pair's sections carry a shear force, so M_j != -M_i; kb is the
    # work-conjugate (M_j - M_i)/2 and the level's check (M_j + d Q_j / 2, section j's reactions alone) agrees
    # by equilibrium (round-off). Free sections make a pure couple: M_j = -M_i, and clamping stiffens (more
    # constraints, minimum potential energy).
    clamped = fourier_pair.solve_level(UNEQUAL, "bending", 1.0, loaded_section="clamped")
    free = fourier_pair.solve_level(UNEQUAL, "bending", 1.0, loaded_section="free")
    G = np.array(clamped.info["section_forces"]["lateral"])
    _, M_i, Q_j, M_j = G @ fourier_pair.relative_motion("bending", "lateral")
    assert abs(Q_j) * (fourier_pair.centres(UNEQUAL)[1] - fourier_pair.centres(UNEQUAL)[0]) > 1e-3 * abs(M_j)
    assert clamped.check_value == pytest.approx(clamped.value, rel=1e-9)
    assert free.check_value == pytest.approx(free.value, rel=1e-9)
    assert clamped.value > free.value


@pytest.mark.parametrize("load", LATERAL)
def test_an_almost_equal_pair_is_continuous_with_the_equal_pair(equal_half, load):
    # Rj/Ri and Ej/Ei -> 1 (full-pair model throughout): the change from the equal pair (half model) must
    # scale with eps: at eps = 1e-3 at most twice eps/0.1 times the change at eps = 0.1 (linear response),
    # plus the estimated errors.
    h = equal_half[load]

    def change(eps):
        r = solve_case(BondedPair(0.6, 2.0, partner_radius_ratio=1 + eps, partner_modulus_ratio=1 + eps),
                       rtol=1e-3, load=load)
        assert r.model == "axisymmetric_pair"
        return r.stiffness / h.stiffness - 1, r.estimated_rel_error

    big, err_big = change(0.1)
    small, err_small = change(1e-3)
    assert abs(big) > 10 * (err_big + h.estimated_rel_error)  # the slope is resolved
    assert abs(small) <= 2 * abs(big) * 1e-2 + err_small + h.estimated_rel_error


@pytest.mark.parametrize("load", ["torsion", "bending"])
def test_homogeneous_cylinder_on_the_full_pair_is_exact(load):
    # lambda = 1, Ei = Ej = Eb, one Poisson's ratio: the full pair is the cylinder r <= R, length L = 2R + Lc.
    # kt = G J / L, kb = E I / L with the sections' in-plane components free (J = pi R^4/2, I = pi R^4/4);
    # both fields are quadratic, so exact in P2 on straight-sided triangles: round-off only (as
    # tests/test_fourier.py on the half model).
    case = BondedPair(1.0, 1.0)
    mesh = mesh2d_pair.mesh_pair_model(case, 2.0, element_order=1).mesh
    out = fourier_pair.solve_mesh(mesh, materials(case), load, fourier_pair.centres(case), 2)
    L = 2 * case.Rp + case.Lc
    G = case.Ep / (2 * (1 + case.poisson))
    exact = G * math.pi * case.Rp**4 / 2 / L if load == "torsion" else case.Ep * math.pi * case.Rp**4 / 4 / L
    assert out["stiffness"] == pytest.approx(exact, rel=1e-10)
    assert out["check_stiffness"] == pytest.approx(exact, rel=1e-10)


def test_auto_picks_the_full_pair_for_every_load_of_an_unequal_pair_and_says_so():
    for load in LATERAL:
        chosen, why = resolve_model("auto", UNEQUAL, load)
        assert chosen == "axisymmetric_pair" and "no mirror symmetry" in why and load in why
        assert resolve_model("auto", EQUAL, load)[0] == "axisymmetric"


# 3D quarter of the pair ------------------------------------------------------------------------------------

#: coarse ladders for make test: 10-node tets, mesh scales (finest last) and the measured 3D estimate. Shear's
#: rim-graded meshes are twice as large per scale, so its ladder starts coarser.
LADDERS = {"torsion": (2.5, 2.5 / 1.5, 2.5 / 1.5**2), "bending": (2.0, 2.0 / 1.5, 2.0 / 1.5**2),
           "shear": (3.0, 2.0, 2.0 / 1.5)}


@pytest.mark.parametrize("load", LATERAL)
def test_3d_quarter_model_of_an_unequal_pair_agrees_within_its_estimate(unequal_results, load):
    # Symmetry planes x = 0, y = 0 only, both sections moved (solid3d.load_constraints_pair). The axisymmetric
    # full pair (converged to 1e-3; its estimate added) must lie within the 3D Richardson estimate of the
    # finest level. Measured (free sections): torsion (scales 2.5-1.11, 6k-31k dofs) 3D off by 2.9e-3,
    # estimate 7.3e-3, order 2.0; bending (2-0.89, 9k-52k) 4.9e-3, 1.2e-2, order 2.0; shear (3-1.33, 9k-37k,
    # rim-graded) 3.8e-3, 5.2e-3, order 2.5. One solve per level (the load's relative motion).
    # The estimate must itself be below 2e-2 (a check that cannot fail otherwise).
    ref = unequal_results[(load, False)]  # solve_case(UNEQUAL, rtol=1e-3, load=load), the module's
    assert ref.model == "axisymmetric_pair"
    scales = LADDERS[load]
    levels = [solid3d.solve_level_pair(UNEQUAL, s, load=load) for s in scales]
    est = estimate(scales, [lv.value for lv in levels])
    assert np.isfinite(est.order) and est.rel_error < 2e-2
    assert abs(levels[-1].value / ref.stiffness - 1) <= est.rel_error + ref.estimated_rel_error
    assert levels[-1].check_value == pytest.approx(levels[-1].value, rel=1e-6)  # the two sections balance


@pytest.mark.slow
@pytest.mark.parametrize("section", ["free", "clamped"])
@pytest.mark.parametrize("load", LATERAL)
def test_3d_pair_ladder_converges_to_the_axisymmetric_pair(load, section):
    # The full 3D ladder (solid3d.solve(pair=True), the one refinement loop) to rtol 5e-3, both section
    # conditions: within the sum of the two estimates; the 3D lateral matrix's rigid motions are null vectors
    # (the 3D space holds them exactly) up to the iterative solves' tolerance (AMG-CG to relative residual
    # 1e-8: measured 1.9e-8 for shear, free), so 1e-6. Measured: shear (free) and torsion (clamped) pass,
    # 95 s and 320 s.
    ref = solve_case(UNEQUAL, rtol=1e-3, load=load, loaded_section=section)
    r = solve_case(UNEQUAL, rtol=5e-3, load=load, loaded_section=section, model="3d_pair")
    assert r.model == "3d_pair"
    assert abs(r.stiffness / ref.stiffness - 1) <= r.estimated_rel_error + ref.estimated_rel_error
    if load != "torsion":
        assert max(r.lateral_stiffness_matrix["rigid_body_residual"].values()) < 1e-6


@pytest.mark.parametrize("load", LATERAL)
def test_cli_solve_an_unequal_pair(load, capsys):
    # The command: a verified stiffness (converged, with its estimate) for every load.
    from bondcontact import cli

    assert cli.main(["solve", "--partner-radius-ratio", "2", "--bond-radius-ratio", "0.5", "--modulus-ratio", "2",
                     "--load", load, "--json"]) == 0
    r = json.loads(capsys.readouterr().out)
    assert r["load"] == load and r["model"] == "axisymmetric_pair" and r["converged"]
    assert r["estimated_rel_error"] <= 1e-3 and r["stiffness"] > 0
    assert "full-pair" in r["model_choice"]
    assert ("lateral_stiffness_matrix" in r) == (load != "torsion")
