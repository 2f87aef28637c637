"""The torsion, bending and shear closed forms (bondcontact.surrogate.closed_form_lateral): their limits.

The limits hold for any fitted constants (they are built in), so the tests use arbitrary constants inside the
fit's bounds as well as the starting ones; the FE comparisons use the half model at the limit itself.
"""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from bondcontact.case import BondedPair
from bondcontact.surrogate import closed_form_lateral as cl

#: constants inside the fit's bounds, away from the starting values: the limits must not depend on them
ODD = {"torsion": [0.7, 0.3, 2.0, 0.1, 0.7], "bending": [1.4, -0.5, 0.9, 3.0, 0.03, 1.2],
       "shear": [0.6, 0.8, 1.3, 1.5, 0.2, 0.4]}


@pytest.mark.parametrize("weight", [0, 1])
@pytest.mark.parametrize("lam, gap, Mp, Mb", [(0.3, 0.05, 1.0, 0.3), (0.02, 0.001, 0.4, 4.0), (1.0, 0.3, 0.4, 0.004),
                                              (0.9, 0.001, 0.4, 40.0), (0.5, 0.0173, 0.4, 0.396)])
def test_core_integral_is_the_integral_it_closes(lam, gap, Mp, Mb, weight):
    # adaptive quadrature of the defining integral (its own tolerance 1e-13); the closed form's round-off:
    # measured 1.4e-14 (u near the series/recurrence switch, and a thin gap)
    sa = math.sqrt(1 - lam**2)

    def f(r):
        s = math.sqrt(1 - r * r)
        return r ** (1 + 2 * weight) / (2 * (s - sa) / Mp + (gap + 2 * (1 - s)) / Mb)

    value = quad(f, 0, lam, epsabs=0, epsrel=1e-13, limit=200)[0]
    assert float(cl.core_integral(lam, gap, Mp, Mb, weight)) == pytest.approx(value, rel=1e-12)


def test_psi_n_series_and_recurrence_agree_at_the_switch():
    # |u| = 0.5 is where psi_n changes method: both sides must be the same function (to round-off)
    for n, (below, above) in enumerate(zip(cl.psi_n(0.5 - 1e-12), cl.psi_n(0.5))):
        exact = quad(lambda t: t**n / (1 + 0.5 * t), 0, 1, epsabs=0, epsrel=1e-13)[0]
        assert float(below) == pytest.approx(exact, rel=1e-11) and float(above) == pytest.approx(exact, rel=1e-11)


@pytest.mark.parametrize("params", ["start", "odd"])
@pytest.mark.parametrize("gap", [0.001, 0.07, 0.3])
@pytest.mark.parametrize("nu", [0.1, 0.4])
def test_homogeneous_cylinder(params, gap, nu):
    # lambda = 1, Ep = Eb, nu_b = nu_p: kt = G J / L and kb = E I / L exactly (L = 2 + g, J = pi/2, I = pi/4;
    # the FE reaches these to round-off, tests/test_fourier.py); shear: the clamped Timoshenko beam
    # 1/(L/(kappa' G A) + L^3/(12 E I)) with kappa' = kappa_factor * Cowper's kappa
    L, G = 2 + gap, 1 / (2 * (1 + nu))
    for load, exact in (("torsion", G * math.pi / 2 / L), ("bending", math.pi / 4 / L)):
        p = cl.START[load] if params == "start" else ODD[load]
        assert float(cl.evaluate(load, p, 1.0, 1.0, gap, nu)) == pytest.approx(exact, rel=1e-12)
    p = cl.START["shear"] if params == "start" else ODD["shear"]
    timoshenko = 1 / (L / (p[2] * float(cl.kappa(nu)) * G * math.pi) + L**3 / (12 * math.pi / 4))
    assert float(cl.evaluate("shear", p, 1.0, 1.0, gap, nu)) == pytest.approx(timoshenko, rel=1e-12)


@pytest.mark.parametrize("load", cl.LOADS)
@pytest.mark.parametrize("beta", [0.1, 1.0, 10.0])
def test_small_neck_is_the_rigid_punch_neck(load, beta):
    # lambda -> 0 at a fixed gap: the two rigid punches (16/3 G a^3; 8 G a^3/(3(1-nu)); 8 G a/(2-nu), plus the
    # rocking under the neck's end moments Q g/2 for shear) in series
    # with the bond cylinder of length g. The closed form's departures are O(lambda) (psi) and O(lambda^2/g)
    # (caps, lens): at lambda = 1e-4, g = 0.1 the relative difference must be below 1e-3
    p = ODD[load]
    lam, gap, nu = 1e-4, 0.1, 0.25
    neck = float(cl.neck(load, lam, beta, gap, nu, kappa_factor=p[2] if load == "shear" else 1.0))
    assert float(cl.evaluate(load, p, lam, beta, gap, nu)) == pytest.approx(neck, rel=1e-3)


@pytest.mark.parametrize("lam, gap", [(0.3, 0.01), (0.8, 0.05), (1.0, 0.001)])
def test_soft_bond_is_the_layer_spring(lam, gap):
    # beta -> infinity: the spheres are rigid against the bond, k -> the lens of bond between rigid spheres:
    # torsion G_b int 2 pi r^3/t dr (simple shear of each ring), bending f_b E_b int pi r^3/t dr,
    # shear kappa' G_b int 2 pi r/t dr (the flexure is O(beta^-1) smaller: negligible at beta = 1e7)
    beta, nub = 1e7, 0.3

    def lens(weight):
        return quad(lambda r: r ** (1 + 2 * weight) / (gap + 2 * (1 - math.sqrt(1 - r * r))), 0, lam,
                    epsabs=0, epsrel=1e-12, limit=200)[0]

    Gb, Eb = 1 / (beta * 2 * (1 + nub)), 1 / beta
    kt = float(cl.evaluate("torsion", ODD["torsion"], lam, beta, gap, 0.25, nub))
    assert kt == pytest.approx(Gb * 2 * math.pi * lens(1), rel=1e-5)
    from bondcontact.surrogate.closed_form import confinement, shape_factor

    fb = float(confinement(ODD["bending"][2] * shape_factor(lam, gap), nub))
    kb = float(cl.evaluate("bending", ODD["bending"], lam, beta, gap, 0.25, nub))
    assert kb == pytest.approx(fb * Eb * math.pi * lens(1), rel=1e-5)
    ks = float(cl.evaluate("shear", ODD["shear"], lam, beta, gap, 0.25, nub))
    assert ks == pytest.approx(ODD["shear"][2] * float(cl.kappa(nub)) * Gb * 2 * math.pi * lens(0), rel=1e-3)


def test_coupling_is_the_statics_of_the_half_body():
    # M = -z_c Q about the sphere's centre (fourier.lateral_summary): exact, z_c = 1 + g/2
    assert float(cl.coupling(0.2, 0.3)) == pytest.approx(-1.15 * 0.2, rel=1e-15)


@pytest.mark.parametrize("load", ["torsion", "bending"])
def test_cylinder_limit_against_the_fe(load):
    # The FE at lambda = 1, Ep = Eb (a P2 isoparametric mesh: its geometry misses the cylinder by ~1e-6,
    # tests/test_fourier.py) against the closed form's exact limit; tolerance: 3 x the FE's own estimated error
    # (the ladder's Richardson estimate with its safety factor 3 already in it), at least 1e-5 for the geometry.
    from bondcontact.fem import fourier

    case = BondedPair(1.0, 1.0, gap_ratio=0.07, poisson=0.25)
    result = fourier.solve(case, load, rtol=1e-3)
    closed = float(cl.evaluate(load, cl.START[load], 1.0, 1.0, 0.07, 0.25))
    assert result.stiffness_normalised == pytest.approx(closed, rel=max(3 * result.estimated_rel_error, 1e-5))


def test_shear_cylinder_limit_against_the_fe_is_timoshenko_within_its_error():
    # The shear of the homogeneous cylinder has no exact closed form: Timoshenko's clamped beam (Cowper's kappa)
    # ignores that the FE's sections cannot warp. Measured: the FE is stiffer by 2.8 % at g = 0.07, nu = 0.25
    # (rtol 1e-3); this bounds that difference (10 %) so a change of model or convention shows, and records
    # that the kappa_factor the fit finds (1.13 on the lateral atlas) absorbs the sections' restraint.
    from bondcontact.fem import fourier

    case = BondedPair(1.0, 1.0, gap_ratio=0.07, poisson=0.25)
    fe = fourier.solve(case, "shear", rtol=1e-3).stiffness_normalised
    closed = float(cl.evaluate("shear", cl.START["shear"], 1.0, 1.0, 0.07, 0.25))
    assert 1.0 < fe / closed < 1.10
    assert np.isfinite(fe)


def _slope_jump_at_equal_moduli(reference, lam, gap, nu, h=1e-4):
    """The jump of d ln |k| / d ln(Ep/Eb) across Ep = Eb, by one-sided differences of step ``h`` (their error on a
    smooth side is below 3e-4 on these references, measured)."""
    def ln_k(beta):
        return float(np.log(np.abs(reference(np.array([lam]), np.array([beta]), np.array([gap]), np.array([nu]),
                                             np.array([nu]))[0])))  # the coupling is negative

    return (ln_k(math.exp(h)) - ln_k(1.0)) / h - (ln_k(1.0) - ln_k(math.exp(-h))) / h


@pytest.mark.parametrize("load", ["normal", "torsion", "bending", "shear", "coupling"])
def test_the_evaluator_breaks_its_spline_where_the_reference_is_kinked(load):
    # evaluator.KINKED_AT_EQUAL_MODULI says which references change slope at Ep = Eb enough for a smooth spline
    # to miss it. A slope jump s (of ln k in ln(Ep/Eb)) left inside a smooth interpolant of cell h (the atlas's
    # Ep/Eb cells next to 1) costs it about s h / 4 (a linear interpolant's error at a kink mid-cell; a cubic's
    # is of the same order): the listed references must jump by enough to cost more than 5e-4, a tenth of the
    # evaluator's 0.5 % goal (measured 2026-12-18 at Rb/Rp 0.98: normal 0.024-0.030 over h = 1.15, torsion
    # 0.017-0.020 and bending 0.012-0.018 over 0.58), the others by so little that it costs less (shear and
    # the coupling 9.3e-4-1.3e-3, from a rim power just above 1: 1.9e-4 at most).  A listed reference's median jump
    # must cost that, not its least: with branch h23-kn's normal reference (the caps' load spreading as a cone) the
    # normal's jumps at Rb/Rp 0.98 are 0.0022-0.0105 over the nine (gap, nu), median 0.0072, over h = 0.58 (they were
    # 0.011-0.019), and the break still halves the evaluator's median error on its 400 check points (0.0113 % without
    # it, 0.0056 % with it; the maximum 0.256 against 0.263 %, as before the change, 0.278 against 0.289 %)
    from bondcontact.surrogate import evaluator

    reference, _ = evaluator._reference(None, load)
    jumps = [abs(_slope_jump_at_equal_moduli(reference, 0.98, gap, nu)) for gap in (0.001, 0.0173, 0.3)
             for nu in (0.1, 0.25, 0.4)]
    ln_beta = np.sort(evaluator.load_atlas(None, load)._nodes[1])
    at = int(np.argmin(np.abs(ln_beta)))
    h = max(ln_beta[at] - ln_beta[at - 1], ln_beta[at + 1] - ln_beta[at])
    if load in evaluator.KINKED_AT_EQUAL_MODULI:
        assert np.median(jumps) * h / 4 > 5e-4, (jumps, h)
    else:
        assert max(jumps) * h / 4 < 5e-4, (jumps, h)


def test_the_rim_power_floor_raises_the_lower_bound_and_the_start_only():
    start, lower, upper = cl.bounds("torsion", 1.0)
    i = cl.PARAMETER_NAMES["torsion"].index("rim_power")
    assert lower[i] == 1.0 and start[i] == 1.0 and upper[i] == cl.UPPER["torsion"][i]
    others = [j for j in range(len(start)) if j != i]
    assert [start[j] for j in others] == [cl.START["torsion"][j] for j in others]
    assert cl.bounds("torsion") == (cl.START["torsion"], cl.LOWER["torsion"], cl.UPPER["torsion"])
    with pytest.raises(ValueError, match="rim_power_floor 3"):
        cl.bounds("torsion", 3.0)  # above the power's upper bound 2


def test_the_evaluators_reference_is_refitted_only_where_the_closed_form_is_cusped():
    # studies.atlas_fit.fit_reference on a coarse part of the packaged lateral atlas (every second node of Rb/Rp,
    # Ep/Eb and Lc/Rp, the equal Poisson pairs): a closed form whose rim power is at least the floor is the
    # reference itself (None: no second fit); otherwise the refit's power sits at or above the floor
    import xarray as xr

    from bondcontact.studies.atlas_fit import fit_reference
    from bondcontact.surrogate.evaluator import PACKAGED_LATERAL_ATLAS

    with xr.open_dataset(PACKAGED_LATERAL_ATLAS) as ds:
        equal = np.flatnonzero(ds.poisson.values == ds.poisson_bond.values)
        part = ds.isel(bond_radius_ratio=slice(None, None, 2), modulus_ratio=slice(None, None, 2),
                       gap_ratio=slice(None, None, 2), poisson_pair=equal).load()
    floor = cl.REFERENCE_RIM_POWER_FLOOR
    assert fit_reference(part, None, "torsion", {"constants": {"rim_power": floor}}) is None
    rec = fit_reference(part, None, "torsion", {"constants": {"rim_power": 0.5}})
    assert rec["constants"]["rim_power"] >= floor
    assert "0.500 < 1" in rec["why"]


@pytest.mark.parametrize("load", cl.LOADS)
def test_the_packaged_evaluator_reference_has_no_cusp(load):
    # the packaged record (rule atlas_fit): a load whose closed form's rim power is below the floor has an
    # evaluator_reference of its own, at or above it, and the packaged evaluator uses it
    from bondcontact.surrogate import evaluator

    closed = cl._record()["closed_form_lateral"][load]["constants"]["rim_power"]
    reference = dict(zip(cl.PARAMETER_NAMES[load], cl.reference_constants(load)))
    assert reference["rim_power"] >= cl.REFERENCE_RIM_POWER_FLOOR
    assert (reference["rim_power"] == closed) == (closed >= cl.REFERENCE_RIM_POWER_FLOOR)
    assert list(evaluator._reference(None, load)[0].p) == cl.reference_constants(load)
