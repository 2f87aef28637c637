"""Verification of the axisymmetric P2 model against closed forms and its own convergence."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from bondcontact import analytical as an
from bondcontact.fem.axisymmetric import solve, solve_level, solve_mesh
from bondcontact.fem.refinement import richardson
from bondcontact.case import BondedPair, ParameterError
from bondcontact.fem.mesh2d import mesh_half_model
from bondcontact.fem.mesher import MeshError
from bondcontact.fem.models import solve_case


def cylinder_mesh(a, L, order=2):
    """A structured r-z rectangle [0, a] x [0, L] with the solver's boundary names (test-only coordinates)."""
    from skfem import MeshTri, MeshTri2

    m = MeshTri.init_tensor(np.linspace(0, a, 4), np.linspace(0, L, 6))
    # orient every triangle counter-clockwise, as gmsh does (the solver refuses det J <= 0)
    p, t = m.p, m.t.copy()
    e1, e2 = p[:, t[1]] - p[:, t[0]], p[:, t[2]] - p[:, t[0]]
    flip = e1[0] * e2[1] - e1[1] * e2[0] < 0
    t[1, flip], t[2, flip] = t[2, flip], t[1, flip].copy()
    m = MeshTri(p, t, sort_t=False)  # MeshTri sorts its vertices by default, losing orientation
    if order == 2:
        m = MeshTri2.from_mesh(m)
    return m.with_boundaries({
        "loaded": lambda x: np.isclose(x[1], L),
        "midplane": lambda x: np.isclose(x[1], 0.0),
        "axis": lambda x: np.isclose(x[0], 0.0),
    }).with_subdomains({"body": lambda x: np.ones(x.shape[1], dtype=bool)})


@pytest.mark.parametrize("order", [1, 2])
@pytest.mark.parametrize("nu", [0.0, 0.3, 0.49])
def test_homogeneous_cylinder_is_exact(order, nu):
    # Uniaxial stress in a free-sided cylinder: F = E pi a^2 u / L. The displacement field
    # (u_r = -nu u r / L, u_z = -u z / L) is linear, so P1 and P2 reproduce it exactly:
    # the only error is round-off in the sparse solve.
    E, a, L, u = 3.0e9, 0.2, 0.7, 1e-3
    F, F_mid, *_ = solve_mesh(cylinder_mesh(a, L, order), {"body": (E, nu)}, u, order)
    exact = E * math.pi * a**2 * u / L
    assert F == pytest.approx(exact, rel=1e-11)
    assert F_mid == pytest.approx(exact, rel=1e-11)


@pytest.mark.parametrize("order", [1, 2])
def test_full_bond_of_particle_material_is_a_cylinder(order):
    # lambda = 1, Ep = Eb: spheres and bond fill the cylinder r <= Rp, |z| <= Rp + Lc/2, loaded
    # at its ends with u_r free, so the force is E pi Rp^2 u / (Rp + Lc/2) whatever the internal
    # interface's shape; the isoparametric elements reproduce the linear field exactly.
    case = BondedPair(1.0, 1.0)
    level = solve_level(case, mesh_scale=2.0, element_order=order)
    exact = case.Ep * math.pi * case.Rp**2 * case.u / (case.Rp + 0.5 * case.Lc)
    assert level.value == pytest.approx(exact, rel=1e-10)


def test_force_converges_faster_than_second_order_on_graded_mesh():
    # lambda = 0.6, Ep/Eb = 2: a bimaterial corner at r = Rb. On an ungraded mesh the force's
    # order is ~1.2 (twice the singular exponent); the corner grading (MeshSizes: h ~ s rho^0.75,
    # floor ~ s^4) is designed for the P2 force's full order 4 (2k), and the measured order over
    # mesh scales 0.5, 0.25, 0.125 is 3.88 (3.86 and 3.94 one and two levels finer). Assert > 3.5.
    case = BondedPair(0.6, 2.0)
    forces = [solve_level(case, s).value for s in (0.5, 0.25, 0.125)]
    extrapolated, order, err = richardson(forces, 0.5, safety=1.0)
    assert order > 3.5
    # Regression pin: the force on mesh scale 0.03125 (1,117,722 dofs, computed once with this mesh
    # family; the levels 0.125-0.03125 extrapolate to 86401.06876, 1.3e-10 from it) is 86401.068775 N;
    # the extrapolated value must be within 1e-8 of it and closer to it than the finest level used here
    # (mesh scale 0.125, 3.1e-8 away).
    fine = 86401.068775
    assert abs(extrapolated / fine - 1) < 1e-8
    assert abs(extrapolated - fine) < abs(forces[-1] - fine)
    assert err < 1e-6


def test_small_neck_limit_matches_rigid_punch_constriction():
    # A thin, narrow neck (Rb/Rp = 0.02, Lc/Rp = 0.002, Ep = Eb): each sphere is a half-space
    # loaded through a circle of radius a = Rb by a nearly rigid disc, compliance (1-nu^2)/(2 E a)
    # (Johnson 1985, 3.8), in series with the column Lc/(Eb pi a^2). Corrections are O(a/Rp) = 2 %
    # (curvature) and O(Lc/a) (non-uniform displacement in the column): allow 3 %.
    case = BondedPair(0.02, 1.0, gap_ratio=0.002)
    fe = solve(case, rtol=1e-3)
    neck = an.neck_stiffness(case.Rp, case.Rp, case.Ep, case.Ep, case.Eb, case.bond_radius_ratio,
                             case.Lc, case.poisson, case.poisson, punch_factor=0.5)
    assert fe.stiffness_N_per_m == pytest.approx(float(neck), rel=0.03)
    # issue 2's first formula (punch_factor 1) is twice as compliant: the FE model refutes it
    neck_issue = an.neck_stiffness(case.Rp, case.Rp, case.Ep, case.Ep, case.Eb, case.bond_radius_ratio,
                                   case.Lc, case.poisson, case.poisson, punch_factor=1.0)
    assert fe.stiffness_N_per_m / float(neck_issue) > 1.8


@pytest.mark.parametrize("lam, bc", [(0.2, "free"), (0.6, "clamped"), (1.0, "free")])
def test_loaded_section_reaction_equals_midplane_reaction(lam, bc):
    # No body forces: the discrete equilibrium makes the two reaction sums equal to round-off.
    level = solve_level(BondedPair(lam, 2.0), 1.0, loaded_section=bc)
    assert level.check_value == pytest.approx(level.value, rel=1e-9)


def test_clamping_the_loaded_section_stiffens():
    # Clamping u_r adds a constraint, so by the minimum of potential energy the force rises.
    case = BondedPair(0.6, 2.0)
    assert solve_level(case, 1.0, loaded_section="clamped").value > solve_level(case, 1.0).value


@pytest.mark.parametrize("lam, ratio", [(0.2, 5.0), (0.05, 5.0)])
def test_error_estimate_is_conservative(lam, ratio):
    # The reported error of solve() must bound the true error; the reference is the
    # Richardson value from three finer levels (its own error is ~1e-6 here).
    case = BondedPair(lam, ratio)
    result = solve(case, rtol=1e-3)
    assert result.converged and result.estimated_rel_error <= 1e-3
    reference, _, _ = richardson([solve_level(case, s).value for s in (0.5, 0.25, 0.125)], 0.5, safety=1.0)
    true_error = abs(result.normal_force_N / reference - 1)
    assert true_error <= result.estimated_rel_error


def test_meshes_are_deterministic():
    case = BondedPair(0.3, 2.0)
    a, b = mesh_half_model(case, 1.0), mesh_half_model(case, 1.0)
    np.testing.assert_array_equal(a.mesh.doflocs, b.mesh.doflocs)
    np.testing.assert_array_equal(a.mesh.t, b.mesh.t)
    # the named facets and elements themselves, not only their names: the boundary conditions sit on them
    assert a.mesh.boundaries.keys() == b.mesh.boundaries.keys() and a.mesh.subdomains.keys() == b.mesh.subdomains.keys()
    for name in a.mesh.boundaries:
        np.testing.assert_array_equal(a.mesh.boundaries[name], b.mesh.boundaries[name], err_msg=name)
    for name in a.mesh.subdomains:
        np.testing.assert_array_equal(a.mesh.subdomains[name], b.mesh.subdomains[name], err_msg=name)


def test_named_groups_cover_the_boundary():
    m = mesh_half_model(BondedPair(0.4, 2.0), 1.0).mesh
    named = np.concatenate([m.boundaries[k] for k in ("loaded", "midplane", "axis", "free", "bond_free")])
    assert np.array_equal(np.sort(named), np.sort(m.boundary_facets()))
    assert len(m.subdomains["sphere"]) + len(m.subdomains["bond"]) == m.t.shape[1]


def test_inverted_element_is_refused():
    m = cylinder_mesh(0.2, 0.7)
    t = m.t.copy()
    t[[0, 1], 0] = t[[1, 0], 0]  # swap two vertices of element 0: its Jacobian changes sign
    from skfem import MeshTri2

    bad = MeshTri2(m.doflocs, t, _boundaries=m._boundaries, _subdomains=m._subdomains)
    with pytest.raises(MeshError, match="non-positive Jacobian"):
        solve_mesh(bad, {"body": (1e9, 0.3)}, 1e-3)


def test_geometry_limits_are_refused_with_their_names():
    with pytest.raises(ParameterError, match="gap_ratio"):
        solve_level(BondedPair(0.5, 2.0, gap_ratio=0.0), 1.0)
    with pytest.raises(ParameterError, match="mesh_scale"):
        solve_level(BondedPair(0.5, 2.0), 3.0)


def test_cli_solve_json():
    out = subprocess.run(
        [sys.executable, "-m", "bondcontact.cli", "solve", "--bond-radius-ratio", "0.6", "--modulus-ratio", "2",
         "--rtol", "1e-2", "--json"], capture_output=True, text=True, check=True)
    result = json.loads(out.stdout)
    for key in ("normal_force_normalised", "normal_force_N", "stiffness_N_per_m", "estimated_rel_error",
                "ndofs", "wall_time_s", "model"):
        assert key in result
    assert result["model"] == "axisymmetric" and "auto" in result["model_choice"]
    # The JSON is the Python API's answer for the same case (same meshes, direct solver: equal to round-off),
    # and its force is within its own error estimate of the verified value F/(Ep Rp^2) = 0.0256003 (the
    # axisymmetric P2 force extrapolated from mesh scales 0.5-0.125, error ~1e-6: tests/test_solid3d.py).
    # Measured: 4.4e-5 off, estimate 4.8e-5 (the finest of three levels, mesh scale 0.5).
    api = solve_case(BondedPair(0.6, 2.0, poisson=0.25), rtol=1e-2)
    assert result["case"] == api.case
    assert result["normal_force_N"] == pytest.approx(api.normal_force_N, rel=1e-12)
    assert abs(result["normal_force_normalised"] / 0.0256003 - 1) <= result["estimated_rel_error"] <= 1e-2


@pytest.mark.parametrize("option, value", [("--rtol", "0"), ("--poisson", "0.5"), ("--bond-radius-ratio", "nan"),
                                           ("--modulus-ratio=-inf", None)])
def test_cli_solve_rejects_bad_values(option, value):
    args = [option] if value is None else [option, value]
    base = {"--bond-radius-ratio": "0.5", "--modulus-ratio": "2"}
    for k, v in base.items():
        if not option.startswith(k):
            args += [k, v]
    out = subprocess.run([sys.executable, "-m", "bondcontact.cli", "solve", *args], capture_output=True, text=True)
    assert out.returncode == 2
    name = option.lstrip("-").split("=")[0].replace("-", "_")
    assert name in out.stderr or option.split("=")[0] in out.stderr


def test_cli_solver_failure_exits_1_naming_the_cause(monkeypatch, capsys):
    from bondcontact import cli
    from bondcontact.fem import axisymmetric

    def broken(case, **_):
        raise MeshError(f"gmsh failed for {case.label()}")

    monkeypatch.setattr(axisymmetric, "solve", broken)
    with pytest.raises(SystemExit) as exit_info:
        cli.main(["solve", "--bond-radius-ratio", "0.5", "--modulus-ratio", "2"])
    assert exit_info.value.code == 1
    err = capsys.readouterr().err
    assert "solve failed" in err and "MeshError: gmsh failed" in err and "Rb/Rp=0.5" in err
