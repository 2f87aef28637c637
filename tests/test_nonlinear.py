"""Finite-strain axisymmetric model: small-strain limit, exact tangent, quadratic Newton, a closed form, clear failures."""

import math
import os

import numpy as np
import pytest

from bondcontact.fem import axisymmetric, nonlinear as nl
from bondcontact.studies import fig9 as fig9_study
from bondcontact.studies import fig9_tables
from bondcontact.case import BondedPair, ParameterError
from bondcontact.output.dataset import missing_cf_attrs
from bondcontact.fem.mesh2d import fillet_points, mesh_half_model
from bondcontact.fem.models import solve_case
from bondcontact.fem.refinement import estimate
from bondcontact.fem.result import ConvergenceError

#: the paper's Fig. 9 case (Sect. 4.2)
FIG9 = dict(bond_radius_ratio=0.2, modulus_ratio=0.2)


@pytest.fixture(scope="module", params=sorted(nl.LAWS))
def fig9_model(request):
    return nl.HalfModel(BondedPair(**FIG9), mesh_scale=2.0, law=request.param)


#: overlaps h/Rp of each law's equilibria on the coarse mesh: St Venant-Kirchhoff softens in compression and
#: its path ends at a limit point (LimitPointError) near h = 0.043 Rp on the built-in kernel's coarsest mesh
#: (past 0.06 on OpenCASCADE's), so its checks stay well below it
FIG9_PATH = {"neo_hookean": [0.02, 0.04, 0.06], "saint_venant_kirchhoff": [0.01, 0.02, 0.03]}


@pytest.fixture(scope="module")
def fig9_path(fig9_model):
    """Equilibria at three overlaps (:data:`FIG9_PATH`) on the coarse mesh, with Newton's records."""
    return list(fig9_model.ramp(FIG9_PATH[fig9_model.law], max_step_ratio=0.02))


@pytest.fixture(autouse=True)
def _slow_only_when_asked(request):
    if request.node.get_closest_marker("slow") and "slow" not in (request.config.getoption("markexpr") or "") \
            and os.environ.get("BONDCONTACT_SLOW_TESTS") != "1":
        pytest.skip("slow: run with -m slow or BONDCONTACT_SLOW_TESTS=1; make reproduce computes the same study")


@pytest.mark.parametrize("law", sorted(nl.LAWS))
def test_tiny_overlap_equals_linear(law):
    # The nonlinear correction is first order in the strain: relative to the linear force it is about +6e-4 h/Rp
    # for neo-Hookean and -2 h/Rp for St Venant-Kirchhoff on this mesh (+0.1 % and -7.8 % at h = 0.04 Rp), so
    # h = 1e-5 Rp gives 6e-9 and 2e-5, inside 1e-4; the linear force of the tangent at u = 0 is the linear
    # model's to round-off, for both laws (both linearise to Hooke's law).
    case = BondedPair(**FIG9, overlap_ratio=1e-5)
    linear = axisymmetric.solve_level(case, mesh_scale=1.0).value
    curve = nl.force_displacement(case, [1e-5], mesh_scale=1.0, law=law)
    assert curve.force_nonlinear[0] == pytest.approx(linear, rel=1e-4)
    assert curve.force_linear[0] == pytest.approx(linear, rel=1e-10)
    assert curve.midplane_force_nonlinear[0] == pytest.approx(curve.force_nonlinear[0], rel=1e-8)


def test_tangent_is_the_derivative_of_the_residual(fig9_model, fig9_path):
    # central differences: truncation ~ eps^2 |f'''|, so halving eps must shrink the mismatch ~4x (it does from
    # eps = 1e-2, mismatch 6e-2, down to eps = 1e-6, 5e-10)
    _, x, _, _ = fig9_path[-1]  # h = 0.06 Rp (0.03 Rp): finite strain at the bimaterial corner
    _, K = fig9_model.assemble(x)
    d = np.random.default_rng(1).standard_normal(x.size) * np.abs(x).max()
    Kd = K @ d
    mismatch = []
    for eps in (1e-5, 5e-6):
        fd = (fig9_model.assemble(x + eps * d, matrix=False) - fig9_model.assemble(x - eps * d, matrix=False)) / (2 * eps)
        mismatch.append(np.linalg.norm(fd - Kd) / np.linalg.norm(Kd))
    assert mismatch[-1] < 1e-7
    assert mismatch[1] < 0.3 * mismatch[0]  # second order: the tangent is exact, not merely close


def test_newton_converges_quadratically(fig9_path):
    records = [record for _, _, _, steps in fig9_path for record in steps]
    pairs = [(r0, r1) for rec in records for r0, r1 in zip(rec.residuals, rec.residuals[1:])
             if r0 < 1e-2 and r1 > 1e-12]  # asymptotic range, above the round-off floor (~5e-14)
    assert len(pairs) >= 3
    for r0, r1 in pairs:
        # quadratic: r1 <= C r0^2; C is the law's (neo-Hookean 0.03-0.08: 3.8e-2 -> 1.1e-4 -> 3.9e-10; St
        # Venant-Kirchhoff up to 1.9: 4.8e-3 -> 4.4e-5 -> 2.4e-9), so C <= 10 and the exponent above 1.8
        assert r1 <= 10.0 * r0**2
        assert math.log(r1) / math.log(r0) > 1.8
    assert all(rec.iterations <= 5 and rec.residuals[-1] <= nl.TOL_RESIDUAL for rec in records)
    assert all(rec.energies[-1] <= nl.TOL_ENERGY for rec in records)


@pytest.mark.parametrize("law", sorted(nl.LAWS))
@pytest.mark.parametrize("nu", [0.0, 0.25, 0.45])
def test_uniaxial_cylinder_matches_closed_form(nu, law):
    # Rb/Rp = 1 with one material is a cylinder in uniaxial stress: a homogeneous, linear displacement field that
    # P2 elements hold exactly, so only Newton's tolerance separates FE from the closed form (to 20 % strain).
    case = BondedPair(bond_radius_ratio=1.0, modulus_ratio=1.0, poisson=nu)
    h = [0.02, 0.1, 0.2]
    curve = nl.force_displacement(case, h, mesh_scale=2.0, max_step_ratio=0.1, law=law)
    exact = [nl.uniaxial_cylinder_force(case, x, law) for x in h]
    np.testing.assert_allclose(curve.force_nonlinear, exact, rtol=1e-9)
    zc = case.Rp * (1 + case.gap_ratio / 2)
    np.testing.assert_allclose(curve.force_linear, case.Ep * math.pi * case.Rp**2 * 0.5 * np.array(h) * case.Rp / zc,
                               rtol=1e-9)
    lz = 1 - 0.5 * 0.2 * case.Rp / zc
    if law == "neo_hookean":
        if nu == 0.0:  # E/2 (1/l - l) pi Rp^2 with l = 1 - u/zc: the explicit closed form
            assert exact[-1] == pytest.approx(0.5 * case.Ep * (1 / lz - lz) * math.pi * case.Rp**2, rel=1e-14)
        assert exact[-1] > curve.force_linear[-1]  # neo-Hookean stiffens in uniaxial compression
    else:  # E lz (1 - lz^2)/2 pi Rp^2 for every nu; it softens
        assert exact[-1] == pytest.approx(0.5 * case.Ep * lz * (1 - lz * lz) * math.pi * case.Rp**2, rel=1e-14)
        assert exact[-1] < curve.force_linear[-1]
    # The closed form against the law's strain energy rather than its own algebra (see below; they agree to 3e-9)
    np.testing.assert_allclose(exact, [uniaxial_force_from_energy(case, x, law) for x in h], rtol=1e-7)


def test_cylinder_limit_second_order_terms():
    # F/F_lin - 1 at small eps = u/zc: SVK -3/2 eps + eps^2/2 exactly (derived in uniaxial_cylinder_force);
    # neo-Hookean at nu = 0: 1/(1 - eps) - (1 - eps) over 2 eps = 1 + eps/2 + O(eps^2); the rate form
    # 1 + (1/2 + 2 nu) eps + O(eps^2). Checked at eps ~ 1e-4, where the O(eps^2) remainder is ~1e-8.
    for nu in (0.0, 0.25, 0.4):
        case = BondedPair(bond_radius_ratio=1.0, modulus_ratio=1.0, poisson=nu)
        zc = case.Rp * (1 + case.gap_ratio / 2)
        h = 2e-4
        eps = 0.5 * h * case.Rp / zc
        lin = case.Ep * math.pi * case.Rp**2 * eps
        svk = nl.uniaxial_cylinder_force(case, h, "saint_venant_kirchhoff") / lin - 1
        assert svk == pytest.approx(-1.5 * eps + 0.5 * eps**2, rel=1e-9)
        rate = nl.rate_form_cylinder_force(case, h) / lin - 1
        assert rate == pytest.approx((0.5 + 2 * nu) * eps, rel=1e-3)
        if nu == 0.0:
            assert nl.uniaxial_cylinder_force(case, h) / lin - 1 == pytest.approx(0.5 * eps, rel=1e-3)
    with pytest.raises(ParameterError, match="uniaxial closed form"):
        nl.rate_form_cylinder_force(BondedPair(**FIG9), 0.04)


def uniaxial_force_from_energy(case: BondedPair, overlap_ratio: float, law: str = "neo_hookean") -> float:
    """The force of the uniaxial cylinder from the law's strain energy, by minimisation.

    neo-Hookean: W = mu/2 (I1 - 3) - mu ln J + lam/2 (ln J)^2 (Bonet & Wood 2008, Eq. 6.28; its P = mu (F - F^-T) +
    lam ln J F^-T is the one nonlinear.neo_hookean evaluates); St Venant-Kirchhoff: W = lam/2 (tr E)^2 + mu E : E
    with E = (F^T F - I)/2 (its S = dW/dE is nonlinear.saint_venant_kirchhoff's). At F = diag(l_r, l_z, l_r): zero lateral traction
    makes l_r minimise W at fixed l_z, and then F = -pi Rp^2 dW/dl_z (envelope theorem). dW/dl_z by central
    differences, step 1e-5: truncation ~1e-10 relative; the minimiser locates l_r to ~1e-8, which enters W
    squared. Nothing here shares code or algebra with nonlinear.uniaxial_cylinder_force.
    """
    from scipy.optimize import minimize_scalar
    from skfem.models.elasticity import lame_parameters

    lam, mu = lame_parameters(case.Ep, case.poisson)
    zc = case.Rp * (1 + case.gap_ratio / 2)
    lz = 1 - 0.5 * overlap_ratio * case.Rp / zc  # each loaded section moves by u = h/2

    def energy(lr, lz):
        if law == "saint_venant_kirchhoff":
            er, ez = (lr * lr - 1) / 2, (lz * lz - 1) / 2
            return lam / 2 * (2 * er + ez) ** 2 + mu * (2 * er * er + ez * ez)
        lnJ = math.log(lr * lr * lz)
        return mu / 2 * (2 * lr**2 + lz**2 - 3) - mu * lnJ + lam / 2 * lnJ**2

    def relaxed(lz):
        return minimize_scalar(lambda lr: energy(lr, lz), bounds=(0.5, 2.0), method="bounded",
                               options={"xatol": 1e-14}).fun

    step = 1e-5
    return -math.pi * case.Rp**2 * (relaxed(lz + step) - relaxed(lz - step)) / (2 * step)


def test_failed_newton_names_the_case():
    # one iteration is never enough, so every step fails and is cut until the path is declared ended
    case = BondedPair(**FIG9)
    with pytest.raises(nl.LimitPointError, match=r"Rb/Rp=0\.2, Ep/Eb=0\.2, .*mesh_scale=2.*Newton did not converge"):
        nl.force_displacement(case, [0.02], mesh_scale=2.0, max_iterations=1)
    curve = nl.force_displacement(case, [0.02], mesh_scale=2.0, max_iterations=1, on_limit="stop")
    assert np.isnan(curve.force_nonlinear[0]) and curve.path_end == 0.0 and "Newton" in curve.limit_message


def test_solve_through_fe_solve_case():
    case = BondedPair(**FIG9, overlap_ratio=0.01)
    result = solve_case(case, rtol=1e-2, kinematics="nonlinear", mesh_scale=2.0)
    assert result.kinematics == "nonlinear" and result.model == "axisymmetric"
    assert len(result.levels) >= 3 and result.converged
    linear = result.levels[-1]["info"]["linear_force_N"]
    assert result.normal_force_N == pytest.approx(linear, rel=2e-3)  # 0.05 % apart at h = 0.01 Rp
    assert result.normal_force_N == pytest.approx(result.midplane_force_N, rel=1e-8)


def test_unconverged_finite_strain_solve_raises_naming_case_error_and_limit():
    # One level (mesh scale 2: the first is always solved), then a budget of one dof stops it (the second is
    # predicted past it: fem.refinement.predicted_dofs); the finite-strain model raises like every model, and
    # allow_unconverged returns the flagged result.
    case = BondedPair(**FIG9, overlap_ratio=0.01)
    with pytest.raises(ConvergenceError) as info:
        nl.solve(case, rtol=1e-6, mesh_scale=2.0, max_dofs=1)
    msg = str(info.value)
    assert f"{case.label()} (finite strain)" in msg and "rtol=1e-06" in msg
    assert "estimated relative error inf" in msg  # one level gives no estimate
    assert "refinement stopped by max_dofs=1 (the next level, mesh_scale 1," in msg
    assert info.value.result.kinematics == "nonlinear" and len(info.value.result.levels) == 1
    flagged = nl.solve(case, rtol=1e-6, mesh_scale=2.0, max_dofs=1, allow_unconverged=True)
    assert not flagged.converged and flagged.normal_force_N == pytest.approx(info.value.result.normal_force_N,
                                                                              rel=1e-12)


@pytest.mark.parametrize("call, message", [
    (lambda c: nl.force_displacement(c, [0.04, 0.02]), "must increase"),
    (lambda c: nl.force_displacement(c, [0.0]), "overlap_ratio"),
    (lambda c: nl.force_displacement(c, [0.02], max_step_ratio=0.0), "max_step_ratio"),
    (lambda c: fig9_study.curve_dataset(c, [0.02], [1.0, 0.6, 0.5]), "constant ratio"),
    (lambda c: nl.solve(c, load_steps=0), "load_steps"),
])
def test_bad_arguments_are_refused(call, message):
    with pytest.raises(ParameterError, match=message):
        call(BondedPair(**FIG9))


def test_fillet_geometry_is_tangent_and_fits():
    # the meniscus circle touches the bond's lateral surface r = Rb at its foot F (centre Rb + rho away, same z)
    # and the sphere from outside at T (|T - O| = Rp, |centre - O| = Rp + rho, T on that line)
    case = BondedPair(**FIG9)
    (qx, qz), (fx, fz), (tx, tz) = fillet_points(case, 0.02)
    zc = 1 + case.gap_ratio / 2
    assert (fx, fz) == (case.bond_radius_ratio, qz) and qx - fx == pytest.approx(0.02, rel=1e-14)
    assert math.hypot(tx, tz - zc) == pytest.approx(1.0, rel=1e-14)
    assert math.hypot(qx, qz - zc) == pytest.approx(1.02, rel=1e-14)
    assert math.hypot(tx - qx, tz - qz) == pytest.approx(0.02, rel=1e-12)
    # the largest that fits: its foot on the mid-plane, (zc^2 - 1 + lam^2) / (2 (1 - lam)) = 0.0695 here
    with pytest.raises(ParameterError, match=r"must be below 0\.0695"):
        fillet_points(case, 0.07)
    with pytest.raises(ParameterError, match="no edge"):
        fillet_points(BondedPair(1.0, 1.0), 0.01)


def test_fillet_mesh_adds_the_meniscus_area():
    # the bond's meshed (r, z) area grows by the meniscus region F -> C (line), C -> T (sphere arc), T -> F (fillet
    # arc), its area by Green's theorem on those curves (an independent quadrature, exact to 1e-11). The sharp
    # bond's area is exact to 2e-10 at mesh_scale 0.5; the fillet arc of radius 0.02 Rp, drawn by P2 edges about
    # 0.01 Rp long, is off by 1.7e-4 of the 5e-5 Rp^2 meniscus (measured), hence rel=1e-3: a wrong or missing
    # meniscus is off by O(1).
    case = BondedPair(**FIG9)
    rho = 0.02
    (qx, qz), (fx, fz), (tx, tz) = fillet_points(case, rho)
    zc = 1 + case.gap_ratio / 2
    lam = case.bond_radius_ratio
    cz = zc - math.sqrt(1 - lam**2)

    def x_dy(x, y):  # integral of x dy along a sampled curve
        return float(np.sum(0.5 * (x[1:] + x[:-1]) * np.diff(y)))

    t = np.linspace(0, 1, 200001)
    a0, a1 = math.atan2(cz - zc, lam), math.atan2(tz - zc, tx)
    sphere = np.cos(a0 + (a1 - a0) * t), zc + np.sin(a0 + (a1 - a0) * t)
    b0, b1 = math.atan2(tz - qz, tx - qx), math.pi
    fillet = qx + rho * np.cos(b0 + (b1 - b0) * t), qz + rho * np.sin(b0 + (b1 - b0) * t)
    area = abs(x_dy(np.array([fx, lam]), np.array([fz, cz])) + x_dy(*sphere) + x_dy(*fillet))

    def bond_area(fillet_ratio):
        from skfem import Basis, ElementTriP2, Functional

        mesh = mesh_half_model(case, 0.5, fillet_ratio=fillet_ratio).mesh
        basis = Basis(mesh, ElementTriP2(), intorder=4, elements=mesh.subdomains["bond"])
        return Functional(lambda w: 1.0 + 0 * w.x[0]).assemble(basis) / case.Rp**2

    assert bond_area(rho) - bond_area(0.0) == pytest.approx(area, rel=1e-3)
    # default: exactly the mesh without the option
    plain, zero = mesh_half_model(case, 1.0).mesh, mesh_half_model(case, 1.0, fillet_ratio=0.0).mesh
    np.testing.assert_array_equal(plain.doflocs, zero.doflocs)
    np.testing.assert_array_equal(plain.t, zero.t)
    filleted = mesh_half_model(case, 1.0, fillet_ratio=rho).mesh
    assert set(filleted.boundaries) == set(plain.boundaries)


def test_fillet_makes_the_linear_force_settle_faster():
    # The sharp bimaterial corner is a singular point of the linear field; the fillet removes it, and the force
    # moves less under refinement: over 0.707 -> 0.5 -> 0.354 the filleted force's two relative changes add up to
    # 0.40 (OpenCASCADE's meridian) and 0.34 (the built-in kernel's) of the sharp edge's.  The observed order
    # on three such levels is not a robust measure of this: on 1 ... 0.177 the sharp edge's successive triples
    # gave 2.8, 1.5, 2.0, 7.5 (OpenCASCADE) and 1.0, 4.1, 0.5, 3.2 (built-in), the fillet's 7.9, 3.6, 2.0, 1.4
    # and 7.6, 3.4, 2.7, 1.5.  Linear solves only.
    case = BondedPair(**FIG9)
    scales = [0.7071067812, 0.5, 0.3535533906]
    moved = {}
    for rho in (0.0, 0.02):
        forces = np.array([nl.HalfModel(case, s, fillet_ratio=rho).linear(case.u)[1] for s in scales])
        moved[rho] = float(np.sum(np.abs(np.diff(forces))) / forces[-1])
    assert moved[0.02] < 0.5 * moved[0.0]


@pytest.mark.slow
def test_fillet_makes_the_finite_strain_difference_converge():
    # Fig. 9's case at h = 0.04 Rp, neo-Hookean, on mesh_scale 1, 0.707, 0.5: with the sharp edge the difference
    # does not converge -- on OpenCASCADE's meridian it drifts (+0.008, -0.197, -0.292 %: no estimate within 10 %
    # of it), on the built-in kernel's the path on mesh_scale 0.5 ends at a limit point (an element at the
    # corner turned inside out) before h = 0.0388 Rp; with a 0.02 Rp fillet it settles on both (+0.101, +0.146,
    # +0.142 % on OpenCASCADE's). The hyperelastic equilibrium does not depend on the load steps, so 0.02 steps
    # reproduce the workflow's 0.01 steps. About 10 s.
    case = BondedPair(**FIG9)
    scales = [1.0, 0.7071067812, 0.5]
    accepted = {}
    for rho in (0.0, 0.02):
        try:
            rd = [(c.force_nonlinear[-1] / c.force_linear[-1] - 1) for c in
                  (nl.force_displacement(case, [0.02, 0.04], s, max_step_ratio=0.02, fillet_ratio=rho)
                   for s in scales)]
        except nl.LimitPointError:
            accepted[rho] = False  # a mesh whose path does not reach h = 0.04 Rp gives no difference there
        else:
            accepted[rho] = estimate(scales, rd).accepts(0.1)
    assert accepted == {0.0: False, 0.02: True}


def test_dataset_table_and_figure(tmp_path):
    from bondcontact.output.fig9_plots import fig9, fig9_convergence

    case = BondedPair(**FIG9)  # overlap_ratio 0.04: the strains are probed there
    parts = [fig9_study.curve_dataset(case, [0.02, 0.04], [2.0, 1.4142135624, 1.0], max_step_ratio=0.02, law=law,
                                      fillet_ratio=rho)
             for law, rho in (("neo_hookean", 0.0), ("saint_venant_kirchhoff", 0.02))]
    ds = parts[0]
    assert missing_cf_attrs(ds) == []
    np.testing.assert_allclose(ds.relative_difference, ds.relative_difference_levels.sel(mesh_scale=1.0))
    # the three coarse levels (mesh scales 2 to 1) are pre-asymptotic: the linear force's estimate is 5.7e-3 where
    # the finest's true error is 1.3e-3 (against a solve to rtol 1e-5); on the mesh family before the corner
    # grading was derived from the singularity the estimate was below 5e-3 and the true error 3.0e-3
    assert np.all(ds.estimated_rel_error_linear < 1e-2) and np.all(np.isfinite(ds.estimated_rel_error_nonlinear))
    # the layer's mean strain at h = 0.04 Rp: the layer takes ~2.2 % of the overlap 0.04 Rp over its 0.07 Rp
    # (a bond 5 x stiffer than the spheres), i.e. ~1.3 % strain; and the strains are far above cement's 0.2 %
    assert np.all((ds.layer_strain_linear > 0.01) & (ds.layer_strain_linear < 0.02))
    assert np.all(ds.max_strain_sphere_nonlinear > 10 * fig9_study.CEMENT_FAILURE_STRAIN)
    merged = fig9_study.merge_curves(parts)
    assert missing_cf_attrs(merged) == [] and merged.sizes["law"] == 2 and merged.sizes["fillet_ratio"] == 2
    assert fig9_tables.cases_of(merged) == [(0.2, "neo_hookean", 0.0), (0.2, "saint_venant_kirchhoff", 0.02)]
    with pytest.raises(ValueError, match="two Fig. 9 datasets"):
        fig9_study.merge_curves([parts[0], parts[0]])
    rows = fig9_tables.write_table(merged, tmp_path / "t.csv", tmp_path / "t.md", at=0.04)
    assert [r["mesh_scale"] for r in rows] == pytest.approx([2.0, 1.4142135624, 1.0] * 2)
    assert abs(rows[2]["relative_difference_pct_at_0.04"]) < 1.0  # neo-Hookean, sharp edge, mesh_scale 1
    assert rows[-1]["relative_difference_pct_at_0.04"] < -5.0  # St Venant-Kirchhoff softens by ~7 % here
    assert "neo-Hookean, fillet_ratio 0: at h/Rp = 0.04 between" in (tmp_path / "t.md").read_text()
    conv = fig9_tables.write_convergence(merged, tmp_path / "c.csv", tmp_path / "c.md", at=0.04, rtol=0.1)
    assert len(conv) == 2 and conv[0]["linear_change_vs_sharp_pct"] == 0.0
    assert "converge" in (tmp_path / "c.md").read_text()
    with pytest.raises(ParameterError, match="table_overlap_ratio"):
        fig9_tables.nonlinearity_rows(ds, at=0.03)
    fig = fig9(merged)
    assert len(fig.axes) == 2 and fig.axes[0].get_ylabel() == "force F = Fn/(Ep Rp 1e-3) [m]"
    assert len(fig.axes[0].lines) == 5  # each law with its edge, the linear force of each edge, the line h = at
    assert len(fig9_convergence(merged).axes) == 4
    assert len(fig9(ds).axes) == 2  # a single case draws too


def _synthetic_fig9(rd_by_case, scales=(2.0, 1.0, 0.5, 0.25)):
    """A merged Fig. 9 dataset with the relative difference at h = 0.04 given per (Ep/Eb, law, fillet) and mesh."""
    import xarray as xr

    keys = sorted(rd_by_case)
    mrs, laws, rhos = (sorted({k[i] for k in keys}) for i in range(3))
    shape = (len(mrs), len(laws), len(rhos), len(scales), 1)
    rd, fl = np.full(shape, np.nan), np.full(shape, np.nan)
    for (mr, law, rho), values in rd_by_case.items():
        i, j, k = mrs.index(mr), laws.index(law), rhos.index(rho)
        rd[i, j, k, :, 0] = values
        fl[i, j, k, :, 0] = 1.0 + 0.01 * rho + 1e-3 * np.asarray(scales) ** 2  # converges at order 2
    dims = ("modulus_ratio", "law", "fillet_ratio", "mesh_scale", "overlap_ratio")
    ends = np.where(np.isnan(rd[..., 0]), 0.03, 0.04)
    return xr.Dataset(
        {"relative_difference_levels": (dims, rd), "normal_force_linear_levels": (dims, fl),
         "path_end_overlap_ratio": (dims[:4], ends), "layer_strain_linear": (dims[:4], np.full(shape[:4], 0.01)),
         "max_strain_sphere_nonlinear": (dims[:4], np.full(shape[:4], 0.1)),
         "max_strain_bond_nonlinear": (dims[:4], np.full(shape[:4], 0.2))},
        coords={"modulus_ratio": mrs, "law": laws, "fillet_ratio": rhos, "mesh_scale": list(scales),
                "overlap_ratio": [0.04], "particle_modulus": 1.0, "particle_radius": 1.0})


def test_convergence_rows_judge_the_ladder():
    # constructed ladders: d = 0.5 % + 0.04 % s^2 converges (order 2, extrapolated 0.5 %, error estimate 3 x 0.0025
    # / 0.5 = 1.5 % of it, last change 0.5 %: both within 10 %); a drift by a constant
    # step never shrinks (not converged); a ladder whose finest mesh ended at a limit point is not converged
    s = np.array([2.0, 1.0, 0.5, 0.25])
    cases = {(0.2, "neo_hookean", 0.0): 0.005 + 0.0004 * s**2, (0.2, "neo_hookean", 0.02): -0.001 * np.arange(4.0),
             (5.0, "neo_hookean", 0.0): np.array([0.06, 0.061, 0.0612, np.nan])}
    rows = {(r["modulus_ratio"], r["fillet_ratio"]): r for r in fig9_tables.convergence_rows(_synthetic_fig9(cases))}
    good, drift, broken = rows[(0.2, 0.0)], rows[(0.2, 0.02)], rows[(5.0, 0.0)]
    assert good["converged"] and good["observed_order"] == pytest.approx(2.0, rel=1e-9)
    assert good["best_estimate_pct"] == pytest.approx(0.5, rel=1e-9)
    assert not drift["converged"] and drift["last_change_pp"] == pytest.approx(0.1)
    assert not broken["converged"] and broken["meshes_reaching"] == 3
    # the fillet's linear change is against the same Ep/Eb's sharp edge: (1 + 0.01 * 0.02) / 1 - 1 = 0.02 %
    assert drift["linear_change_vs_sharp_pct"] == pytest.approx(0.02, rel=1e-6) and good["linear_change_vs_sharp_pct"] == 0
    text = fig9_tables.convergence_markdown(list(rows.values()))
    assert "converges to +0.5 %" in text and "1 of the 4 meshes end at a limit point" in text
