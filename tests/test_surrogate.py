"""The closed form's limits, the atlas evaluator (exact at nodes, refusing outside), the load registry."""

import math

import numpy as np
import pytest
import xarray as xr
from scipy.integrate import quad

from bondcontact import analytical
from bondcontact.fem import loads
from bondcontact.case import ParameterError
from bondcontact.studies import atlas as atlas_study
from bondcontact.surrogate import closed_form as cf
from bondcontact.surrogate.evaluator import Atlas, OutsideDomain

#: constants with every fitted term switched on (the committed ones are read where a test needs them)
PARAMS = np.array([0.54, -0.04, 1.2, 1.45, 14.9, 3.06, 0.087, 0.055, 0.68, 19.1, 0.40, 0.74, 1.27, 0.21, 0.4, 2.4, 0.6,
                   0.12, -0.07, 2.0, 2.3])


# --- the closed form --------------------------------------------------------------------------------------

@pytest.mark.parametrize("lam, gap, b, eta", [(0.02, 0.01, 1.0, 1.0), (0.5, 0.001, 10.0, 0.9), (1.0, 0.3, 0.01, 1.0),
                                              (0.9, 0.05, 0.5, 0.8), (0.3, 0.1, 1.0 + 1e-7, 1.0)])
def test_core_columns_is_the_integral_it_closes(lam, gap, b, eta):
    # K_c = int_0^lam 2 pi r dr / (2 eta (s - s_a) + b t), s = sqrt(1 - r^2), t = g + 2 (1 - s): adaptive
    # quadrature to 1e-12; the closed form differs by round-off (and the series branch near b = eta)
    sa = math.sqrt(1 - lam**2)
    value, _ = quad(lambda r: 2 * math.pi * r / (2 * eta * (math.sqrt(1 - r * r) - sa)
                                                 + b * (gap + 2 * (1 - math.sqrt(1 - r * r)))),
                    0, lam, epsabs=0, epsrel=1e-12, limit=200)
    assert float(cf.core_columns(lam, gap, b, eta)) == pytest.approx(value, rel=1e-9)


@pytest.mark.parametrize("gap", [0.001, 0.07, 0.3])
@pytest.mark.parametrize("nu", [0.1, 0.25, 0.4])
def test_homogeneous_cylinder_is_exact(gap, nu):
    # lambda = 1, Ep = Eb, nu_b = nu_p: the body is a cylinder of radius Rp and length 2 Rp + Lc under uniform
    # uniaxial stress (frictionless sections), k = pi/(2 + g) exactly; every fitted term vanishes there
    assert float(cf.kn(1.0, 1.0, gap, nu, nu, params=PARAMS)) == pytest.approx(math.pi / (2 + gap), rel=1e-13)
    assert float(cf.skeleton(1.0, 1.0, gap, nu)) == pytest.approx(math.pi / (2 + gap), rel=1e-13)


@pytest.mark.parametrize("gap", [0.01, 0.1])
@pytest.mark.parametrize("nu", [0.1, 0.25, 0.4])
def test_small_neck_is_the_rigid_punch_neck(gap, nu):
    # lambda -> 0 at fixed gap, Ep = Eb: two half-spaces under a rigid punch of radius Rb, (1 - nu^2)/(2 E Rb)
    # each, in series with the bond column Lc/(Eb pi Rb^2) (analytical.neck_stiffness, punch_factor 1/2).
    # The closed form's corrections are O(lambda) and O(lambda^2/g): 1e-4 at lambda = 1e-5.
    lam = 1e-5
    neck = analytical.neck_stiffness(1.0, 1.0, 1.0, 1.0, 1.0, lam, gap, nu, nu, punch_factor=0.5)
    assert float(cf.kn(lam, 1.0, gap, nu, nu, params=PARAMS)) == pytest.approx(float(neck), rel=1e-4)


def local_f(r, lam, gap, nub, shape, gradient, spheres=0.0, beta=np.inf, nu=None):
    # the lens's local confinement at radius r (closed_form's module docstring), from its definition:
    # S = shape contrast ell/(2 t), 1/ell = 1/lam + gradient t'/t, t = g + 2 (1 - sqrt(1 - r^2)), t' = 2 r/s at
    # sqrt(r^2 + r0^2), 1/r0^2 = 1/g + 1/lam^2, reduced by the spheres; the contrast 1 + e_p/(nu_b beta), the
    # sphere's face's radial strain e_p = (1 - lam^2) (1 - 2 nu_p)(1 + nu_p)/2 - lam^2 nu_p (without nu_p: 1 - 1/beta)
    s = math.sqrt(1 - r * r)
    r0_2 = 1 / (1 / gap + 1 / lam**2)
    t, slope = gap + 2 * (1 - s), 2 * math.sqrt(r * r + r0_2) / s
    if nu is None:
        contrast = 1 - 1 / beta
    else:
        e_p = (1 - lam**2) * (1 - 2 * nu) * (1 + nu) / 2 - lam**2 * nu
        contrast = max(1 + e_p / (nub * beta), 0.0)
    S = shape * contrast / (2 * t * (1 / lam + gradient * slope / t))
    S /= 1 + spheres * S * float(cf.confined_ratio(nub)) / beta
    return float(cf.confinement(S, nub)), t, s


@pytest.mark.parametrize("lam, gap", [(0.05, 0.3), (0.3, 0.01), (1.0, 0.001)])
@pytest.mark.parametrize("nub", [0.1, 0.4])
def test_soft_bond_is_the_layer_spring(lam, gap, nub):
    # Ep/Eb -> inf: the spheres are rigid, k -> (Eb/Ep) int 2 pi r f(r) dr / t(r), the lens of bond with each
    # column confined as a layer bonded between rigid plates at its own shape factor (the fitted shape and
    # gradient constants are the ones left in that limit; the contrast factor tends to 1), by adaptive
    # quadrature to 1e-10.  The spheres' share is O(Rp/(beta Lc)): 1e-7 at beta = 1e10; the closed form's
    # 6-point rule (test_local_confinement_is_its_integral) differs by 2.1e-4 at most here (measured: the thin
    # lens at lambda = 1, nu_b = 0.4; 1.6e-5 at lambda = 0.3, under 1e-7 for the disc)
    beta = 1e10

    def integrand(r):
        f, t, _ = local_f(r, lam, gap, nub, PARAMS[12], PARAMS[13])
        return 2 * math.pi * r * f / t

    kw = dict(epsabs=0, epsrel=1e-10, limit=400, points=[min(lam, 10 * math.sqrt(gap))])
    layer = quad(integrand, 0, lam, **kw)[0]
    assert float(cf.kn(lam, beta, gap, 0.25, nub, params=PARAMS)) == pytest.approx(layer / beta, rel=5e-4)


#: soft bonds across the lens's regimes (a disc, thin and thick lenses, a bond at the equator; nu_b 0.1 to 0.4)
POINTS_SOFT = [(0.02, 10.0, 0.0173, 0.4), (0.3, 3.0, 0.001, 0.25), (1.0, 100.0, 0.001, 0.4), (0.6, 1.5, 0.3, 0.1),
               (0.95, 30.0, 0.02, 0.35)]


@pytest.mark.parametrize("lam, beta, gap, nub", POINTS_SOFT)
@pytest.mark.parametrize("as_kn_block", [False, True])
def test_local_confinement_is_its_integral(lam, beta, gap, nub, as_kn_block):
    # R = int 2 pi r dr / (2 eta (s - s_a) + beta t / f(r)) over the same with f = 1, and f's load-weighted
    # mean: the 6-point Gauss-Legendre rule in ln(1 + r^2/g) against adaptive quadrature (1e-11); they agree
    # to 5.1e-4 at worst here (measured: f's mean on the thin lens at lambda = 1; R there 8.4e-5, elsewhere
    # 2e-5 or better), asserted to 1e-3.  as_kn_block: with kn_block's contrast 1 - nu_p/(nu_b beta) (nu_p = 0.25
    # against nu_b 0.1-0.4)
    eta, sa = 0.8, math.sqrt(1 - lam * lam)
    t = cf.Terms(lam, beta, gap, 0.25, nub)
    extra = dict(contrast=t.bond_contrast) if as_kn_block else {}
    R, f_mean = cf.local_confinement(PARAMS[12], PARAMS[13], PARAMS[5], t, np.array([eta]), **extra)
    kw_f = dict(nu=0.25) if as_kn_block else {}
    if as_kn_block and t.bond_contrast[0] == 0:
        assert R[0] == 1.0 and f_mean[0] == 1.0
        return

    def column(r, with_f, weight=False):
        f, th, s = local_f(r, lam, gap, nub, PARAMS[12], PARAMS[13], PARAMS[5], beta, **kw_f)
        value = 2 * math.pi * r / (2 * eta * (s - sa) + beta * th / (f if with_f else 1.0))
        return value * f if weight else value

    kw = dict(epsabs=0, epsrel=1e-11, limit=400, points=[min(lam, 10 * math.sqrt(gap))])
    held, free = quad(column, 0, lam, args=(True,), **kw)[0], quad(column, 0, lam, args=(False,), **kw)[0]
    assert float(R[0]) == pytest.approx(held / free, rel=1e-3)
    assert float(f_mean[0]) == pytest.approx(quad(column, 0, lam, args=(True, True), **kw)[0] / held, rel=1e-3)
    assert float(R[0]) > 1.0


def test_rigid_plate_factor_is_the_bessel_ratio():
    # B(x) = 1 - 2 I1(x)/(x I0(x)) (scipy's scaled Bessel functions; the series x^2/8 - x^4/48 below 1e-4) against
    # the table's interpolation, log-uniform over 1e-6 <= x <= 1e7: measured 2.8e-6 at worst, asserted to 5e-6
    from scipy.special import i0e, i1e

    x = np.exp(np.random.default_rng(1).uniform(np.log(1e-6), np.log(1e7), 200000))
    exact = np.where(x > 1e-4, 1 - 2 * i1e(x) / (x * i0e(np.maximum(x, 1e-4))), x * x / 8 - x**4 / 48)
    np.testing.assert_allclose(cf.rigid_plate_factor(x), exact, rtol=5e-6)
    m = float(cf.confined_ratio(0.3))  # the same B as confinement's: x^2 = 48 (G/M) S^2 at S = 3
    B = float(cf.rigid_plate_factor(np.array([3.0 * math.sqrt(48 / (2 * 1.3 * m))]))[0])
    assert float(cf.confinement(3.0, 0.3)) == pytest.approx(1 + (m - 1) * B, rel=1e-5)


def test_plate_factor_is_the_bessel_ratio_to_round_off():
    # confinement's B(x) = 1 - 2 I1(x)/(x I0(x)): below x = 8 by the quotient of two power series, against the same
    # series summed exactly in fractions (to 1e-25) at 60 points log-uniform in [1e-4, 8] and at 8 itself: within
    # 2 ulp (measured 4.4e-16); against scipy's scaled Bessel functions within 1.5e-15 absolute (their quotient's
    # cancellation as x -> 0: they differ from the exact value by 9e-16 at worst), identical above 8
    from fractions import Fraction

    from scipy.special import i0e, i1e

    from bondcontact.surrogate.confinement import plate_factor

    def exact(x):
        q, i0, i1, term = Fraction(x) ** 2 / 4, Fraction(0), Fraction(0), Fraction(1)
        for k in range(70):
            i0 += term
            i1 += term / (k + 1)
            term = term * q / ((k + 1) ** 2)
        return float((i0 - i1) / i0)

    x = np.append(np.exp(np.random.default_rng(3).uniform(np.log(1e-4), np.log(8.0), 60)), 8.0)
    np.testing.assert_allclose(plate_factor(x), [exact(v) for v in x], rtol=4.5e-16, atol=0)
    y = np.exp(np.random.default_rng(4).uniform(np.log(1e-4), np.log(1e4), 100000))
    bessel = 1.0 - 2.0 * i1e(y) / (y * i0e(y))
    np.testing.assert_allclose(plate_factor(y), bessel, rtol=0, atol=1.5e-15)
    assert np.array_equal(plate_factor(y[y > 8]), bessel[y > 8])


def test_no_confinement_where_the_bond_is_not_softer():
    # beta <= 1, nu_b = nu_p: f = 1 and R = 1 exactly with the default contrast 1 - 1/beta, and with kn_block's where
    # the sphere's face contracts at least as much as the bond (at lambda = 1, where the homogeneous cylinder relies
    # on it, and for a stiff bond near the equator); a neck at Ep = Eb is confined by the half-space's face
    t = cf.Terms(np.array([1.0, 1.0, 0.7, 0.3]), np.array([1.0, 0.5, 0.01, 1.0]), 0.01, 0.3)
    R, f_mean = cf.local_confinement(PARAMS[12], PARAMS[13], PARAMS[5], t, 1.0)
    assert R.tolist() == [1.0] * 4 and f_mean.tolist() == [1.0] * 4
    R, f_mean = cf.local_confinement(PARAMS[12], PARAMS[13], PARAMS[5], t, 1.0, contrast=t.bond_contrast)
    assert R[:3].tolist() == [1.0] * 3 and f_mean[:3].tolist() == [1.0] * 3
    assert R[3] > 1.0


def test_the_evaluators_normal_reference_has_a_rim_the_nodes_resolve():
    # the packaged record (rule atlas_fit): the closed form's rim is narrower than REFERENCE_RIM_WIDTH_FLOOR, so the
    # evaluator's reference is the form refitted with the width at the floor (evaluator_reference), and the packaged
    # evaluator uses it; studies.atlas_fit.fit_reference refits only a form whose rim is narrower
    from bondcontact.studies.atlas_fit import fit_reference
    from bondcontact.surrogate import evaluator

    floor = cf.REFERENCE_RIM_WIDTH_FLOOR
    closed = cf.constants()["closed_form"]["constants"]
    reference = dict(zip(cf.PARAMETER_NAMES, cf.reference_constants()))
    assert closed["rim_width"] < floor <= reference["rim_width"]
    assert list(evaluator._reference(None, "normal")[0].p) == cf.reference_constants()
    assert "evaluator_reference" in evaluator._reference(None, "normal")[1]
    assert fit_reference(None, None, "normal", {"constants": {"rim_width": floor}}) is None


def test_contrasts_are_the_lateral_strain_mismatch():
    # bond: 1 + e_p/(nu_b beta), e_p the sphere's face's radial strain per unit stress, a half-space's
    # (1 - 2 nu_p)(1 + nu_p)/2 weighted by 1 - lam^2 and a cylinder's -nu_p by lam^2; spheres: 1 - nu_b beta/nu_p,
    # each clipped at 0.  At lambda = 1 and nu_b = nu_p they are the moduli's contrasts 1 - 1/beta (Terms.soft) and
    # 1 - beta, 0 at Ep = Eb (so the homogeneous cylinder stays exact); at Ep = Eb a bond of higher Poisson ratio is
    # confined: 1 - 0.25/0.4 = 0.375; the bond's tends to 1 as it softens
    beta = np.array([0.01, 0.3, 1.0, 3.0, 100.0])
    t = cf.Terms(1.0, beta, 0.01, 0.3)
    np.testing.assert_allclose(t.bond_contrast, t.soft, rtol=1e-15, atol=0)
    np.testing.assert_allclose(t.sphere_contrast, np.maximum(1 - beta, 0), rtol=1e-15, atol=0)
    t = cf.Terms(1.0, 1.0, 0.01, 0.25, np.array([0.4, 0.1]))
    assert t.bond_contrast.tolist() == pytest.approx([0.375, 0.0]) and t.sphere_contrast.tolist() == [0.0, 0.6]
    t = cf.Terms(0.5, beta, 0.01, 0.3)
    e_p = 0.75 * 0.4 * 1.3 / 2 - 0.25 * 0.3
    np.testing.assert_allclose(t.bond_contrast, np.maximum(1 + e_p / (0.3 * beta), 0), rtol=1e-14)
    assert float(cf.Terms(0.5, 1e12, 0.01, 0.3).bond_contrast[0]) == pytest.approx(1.0, rel=1e-11)
    # and it stiffens the core: kn grows with nu_b at Ep = Eb, nu_p fixed (the FE at Rb/Rp 0.02, Lc/Rp 0.0173:
    # +6 % from nu_b 0.25 to 0.4 against the form without it)
    k = cf.kn(0.3, 1.0, 0.02, 0.25, np.array([0.25, 0.4]), params=PARAMS)
    assert k[1] > k[0]


@pytest.mark.parametrize("gap", [0.01, 0.1])
@pytest.mark.parametrize("nu", [0.1, 0.25, 0.4])
def test_small_stiff_neck_is_the_bonded_punch_neck(gap, nu):
    # lambda -> 0 at fixed gap, a bond far stiffer than the spheres (Ep/Eb = 1e-4): Mossakovskii's bonded rigid
    # punch on each half-space, (1 - nu^2)/(2 E Rb) / bonded_punch_ratio(nu), in series with the bond column
    # (Ep/Eb) Lc/(E pi Rb^2); the uniform-load weight (1/cosh(ln beta/w) = 0.05 here) and the sphere's confinement
    # only act at finite lambda.  Corrections: O(lambda), the caps' lambda^2/(beta g) and (1 - beta)^p2: 1e-4
    lam, beta = 1e-5, 1e-4
    punch = (1 - nu**2) / (2 * lam) / float(cf.bonded_punch_ratio(nu))
    neck = 1 / (2 * punch + beta * gap / (math.pi * lam**2))
    assert float(cf.kn(lam, beta, gap, nu, nu, params=PARAMS)) == pytest.approx(neck, rel=2e-4)


def test_a_bond_of_another_poisson_ratio_drags_the_spheres_face():
    # Terms.face_drag: 1 + (B_p - 1)/e_p beta (nu_b - nu_p)/(1 + beta), B_p Mossakovskii's bonded_punch_ratio, e_p =
    # (1 - 2 nu_p)(1 + nu_p)/2; None (no factor) for nu_b = nu_p, so the fit's equal pairs do not see it
    assert cf.Terms(0.3, 0.1, 0.01, 0.25).face_drag is None
    beta = np.array([1e-9, 0.1, 1.0, 100.0])
    t = cf.Terms(0.3, beta, 0.01, 0.25, 0.4)
    gain = (float(cf.bonded_punch_ratio(0.25)) - 1.0) / (0.5 * 0.5 * 1.25)
    np.testing.assert_allclose(t.face_drag, 1.0 + gain * 0.15 * beta / (1.0 + beta), rtol=1e-14)
    assert t.face_drag[0] == pytest.approx(1.0, abs=1e-9)  # a rigid bond: the bonded punch, whatever nu_b
    # it divides the truncated sphere's compliance: kn grows with nu_b at fixed nu_p, and a block mixing equal and
    # unequal pairs gives each pair its own value
    k = cf.kn(0.3, 0.1, 0.01, 0.25, np.array([0.1, 0.25, 0.4]), params=PARAMS)
    assert k[0] < k[1] < k[2]
    mixed = cf.kn(np.array([0.3, 0.3]), 0.1, 0.01, 0.25, np.array([0.25, 0.4]), params=PARAMS)
    assert mixed[0] == float(cf.kn(0.3, 0.1, 0.01, 0.25, params=PARAMS)) and mixed[1] == pytest.approx(k[2], rel=1e-15)


@pytest.mark.parametrize("nu", [0.1, 0.4])
def test_a_thin_stiff_disc_holds_the_face_less_than_a_rigid_punch(nu):
    # the bonded punch's gain times rho/(1 + rho), rho = plate_rigidity (g + w)/(beta lambda): the disc's membrane
    # stiffness over the face's.  A thinner disc holds the face less (less stiff); as rho -> infinity (plate_rigidity
    # large) the form is the one without the factor
    lam, beta = 0.05, 0.1
    thin, thick = (float(cf.kn(lam, beta, g, nu, params=PARAMS)) for g in (0.001, 0.3))
    rigid = PARAMS.copy()
    rigid[20] = 1e12
    assert thin < float(cf.kn(lam, beta, 0.001, nu, params=rigid))
    assert float(cf.kn(lam, beta, 0.3, nu, params=rigid)) / thick - 1 < (
        float(cf.kn(lam, beta, 0.001, nu, params=rigid)) / thin - 1)


@pytest.mark.parametrize("lam", [0.3, 0.8])
def test_uniform_load_weight_is_one_at_equal_moduli_and_fades_either_way(lam):
    # u = 1/cosh(ln beta / w): its terms (psi's exponent, the Poisson fade) take their full value at Ep = Eb and
    # vanish as the disc becomes a rigid punch or a soft lens; with both constants 0 the form is the one without them
    off = PARAMS.copy()
    off[17] = off[18] = 0.0
    far = np.array([1e-30, 1e30])
    on = cf.kn(lam, far, 0.01, 0.3, params=PARAMS)
    np.testing.assert_allclose(on, cf.kn(lam, far, 0.01, 0.3, params=off), rtol=1e-12)
    assert float(cf.kn(lam, 1.0, 0.01, 0.3, params=PARAMS)) != pytest.approx(float(cf.kn(lam, 1.0, 0.01, 0.3,
                                                                                         params=off)), rel=1e-3)


@pytest.mark.parametrize("beta", [0.01, 0.1])
@pytest.mark.parametrize("nu", [0.1, 0.25, 0.4])
def test_a_stiff_bond_stiffens_before_it_reaches_the_equator(beta, nu):
    # the committed constants, next to the equator (once between the atlas's last nodes, Rb/Rp 0.92 and 1; now
    # fitted on nodes at 0.98, 0.993, 0.9985, 0.9999 too): of the rise of kn from Rb/Rp 0.96 to 1, most comes before
    # 0.998, as in the FE (Lc/Rp 0.0173, rtol 1e-3, computed for this test with studies.atlas._solve_cases: 0.58,
    # 0.61, 0.67 for Ep/Eb 0.01 and nu 0.1, 0.25, 0.4; 0.86, 0.87, 0.88 for 0.1); the closed form gives 0.57, 0.61,
    # 0.73 and 0.76, 0.82, 0.97 with the rim's reach growing with the sphere's M/G (branch h21-kn; 0.66-0.96 with
    # the width alone at its bound 0.05, 0.70-0.92 before branch kn-form's refit).  A rim narrower than the nodes
    # resolved (width 1e-4, where a fit put it once without the nodes next to the equator) gave 0.03-0.44: a cliff
    # at the equator.  And no dip on the way: kn grows from 0.9 to 0.999 in steps of 0.001.
    k = cf.kn(np.array([0.96, 0.998, 1.0]), beta, 0.0173, nu)
    assert (k[1] - k[0]) / (k[2] - k[0]) > 0.5
    assert np.all(np.diff(cf.kn(np.linspace(0.9, 0.999, 100), beta, 0.0173, nu)) > 0)


def test_lens_columns_is_the_free_column_for_a_thin_neck():
    # lambda^2 << g: t(r) ~ g, the lens is the column Eb pi Rb^2 / Lc (relative deviation ~ lambda^2/(2 g)), and
    # its shape factor that of a disc of thickness Lc, Rb/(2 Lc)
    assert float(cf.lens_columns(1e-3, 0.1)) == pytest.approx(math.pi * 1e-6 / 0.1, rel=1e-4)
    assert float(cf.shape_factor(1e-3, 0.1)) == pytest.approx(1e-3 / 0.2, rel=1e-4)


@pytest.mark.parametrize("X", [0.3, 30.0, 1000.0])
def test_loaded_radius_ratio_is_the_half_space_integral(X):
    # the rigid-punch radius of a half-space under p = 1/(1 + X rho^2) on rho <= 1, pi P^2/(2 I) with I the double
    # integral of p p'/|x - x'| (over the rings: 8 pi K(m)/(r + s), m = 4 r s/(r + s)^2, a logarithmic singularity at
    # s = r), over the uniform load's 3 pi^2/32, by nested adaptive quadrature; the table is good to 4.4e-4 between its
    # points (confinement._LOADED_RADIUS_LN's comment): measured here 9.1e-5, 2.1e-4, 7e-7
    from scipy.special import ellipk

    def p(r):
        return 1.0 / (1.0 + X * r * r)

    def w(r):
        return quad(lambda s: p(s) * s * 8 * math.pi * ellipk(min(4 * r * s / (r + s) ** 2, 1 - 1e-16)) / (r + s), 0, 1,
                    points=[r], limit=200, epsabs=0, epsrel=1e-7)[0]

    kw = {"points": [min(1.0, 1 / math.sqrt(X))], "limit": 200, "epsabs": 0, "epsrel": 1e-6}
    integral = quad(lambda r: p(r) * r * w(r), 0, 1, **kw)[0]
    load = 2 * math.pi * quad(lambda r: p(r) * r, 0, 1, **kw)[0]
    exact = math.pi * load**2 / (2 * integral) / (3 * math.pi**2 / 32)
    assert float(cf.loaded_radius_ratio(X)) == pytest.approx(exact, rel=5e-4)
    assert float(cf.loaded_radius_ratio(0.0)) == 1.0


def test_confinement_limits():
    # thin layer (S -> inf): uniaxial strain, M/E = (1 - nu)/((1 + nu)(1 - 2 nu)) = 1.2 at nu = 0.25;
    # thick (S -> 0): free; small S: 1 + 2 S^2 (1 - E/M)(3 G/E), the incompressible 1 + 2 S^2 as nu -> 1/2
    assert float(cf.confinement(1e5, 0.25)) == pytest.approx(1.2, rel=1e-4)
    assert float(cf.confinement(0.0, 0.25)) == 1.0
    S, nu = 1e-2, 0.3
    m = (1 - nu) / ((1 + nu) * (1 - 2 * nu))
    assert float(cf.confinement(S, nu)) - 1 == pytest.approx(2 * S**2 * (1 - 1 / m) * 1.5 / (1 + nu), rel=1e-3)


def test_bonded_punch_ratio():
    # Mossakovskii's bonded over the frictionless rigid punch: ln 3 at nu = 0, 1 at nu = 1/2
    assert float(cf.bonded_punch_ratio(0.0)) == pytest.approx(math.log(3.0), rel=1e-14)
    assert float(cf.bonded_punch_ratio(0.5)) == pytest.approx(1.0, rel=1e-12)
    assert float(cf.bonded_punch_ratio(0.25)) == pytest.approx(0.75 * math.log(2.0) / 0.5, rel=1e-14)


# --- the evaluator on a synthetic atlas ----------------------------------------------------------------------

def synthetic_atlas(residual=lambda lam, mr, g, nu: 0.1 * np.sin(np.log(lam)) * np.cos(np.log(mr) / 3) + g + nu,
                    mr=(0.01, 0.1, 1.0, 10.0, 100.0)):
    lam = np.array([0.02, 0.05, 0.1, 0.2, 0.4, 0.7, 1.0])
    mr = np.array(mr)
    gap = np.array([0.001, 0.01, 0.1, 0.3])
    nus = np.array([0.1, 0.25, 0.4])
    grids = np.meshgrid(lam, mr, gap, nus, indexing="ij")
    k = cf.kn(*grids, grids[3], params=PARAMS) * np.exp(residual(*grids))
    dims = ("radius_ratio", "bond_radius_ratio", "modulus_ratio", "gap_ratio", "poisson_pair")
    return xr.Dataset(
        {"kn": (dims, k[None]), "kn_estimated_rel_error": (dims, np.full((1,) + k.shape, 1e-4))},
        coords={"radius_ratio": [1.0], "bond_radius_ratio": lam, "modulus_ratio": mr, "gap_ratio": gap,
                "poisson_pair": np.arange(3), "poisson": ("poisson_pair", nus),
                "poisson_bond": ("poisson_pair", nus)},
        attrs={"rtol": 1e-3, "loads_computed": "normal"})


def test_evaluator_is_exact_at_the_nodes():
    ds = synthetic_atlas()
    ev = Atlas(ds)
    g = np.meshgrid(ds.bond_radius_ratio, ds.modulus_ratio, ds.gap_ratio, ds.poisson, indexing="ij")
    k = ev(*g)
    # an interpolating spline: round-off only
    np.testing.assert_allclose(k, ds.kn.values[0], rtol=1e-12)


def test_evaluator_interpolates_a_smooth_residual_between_nodes():
    # the residual over the reference (here the closed form with PARAMS) is smooth in the transformed
    # coordinates, so cubic splines on these nodes follow it to well under 1 % between the nodes (a check of the
    # machinery, not of the FE atlas's own error)
    res = lambda lam, mr, g, nu: 0.1 * np.sin(np.log(lam)) * np.cos(np.log(mr) / 3) + 0.02 * np.log(g) + nu
    ev = Atlas(synthetic_atlas(res), params=PARAMS)
    rng = np.random.default_rng(1)
    lam, mr, g = (np.exp(rng.uniform(np.log(a), np.log(b), 200)) for a, b in ((0.02, 1), (0.01, 100), (0.001, 0.3)))
    nu = rng.uniform(0.1, 0.4, 200)
    exact = cf.kn(lam, mr, g, nu, params=PARAMS) * np.exp(res(lam, mr, g, nu))
    assert np.max(np.abs(ev(lam, mr, g, nu) / exact - 1)) < 0.01


def test_evaluator_follows_a_slope_change_at_equal_moduli():
    # the normal load's reference changes slope at Ep = Eb (closed_form.Terms.soft/.stiff), so its residual may
    # too; on the default grid's nine moduli the spline is only continuous at that node, each side a cubic
    # spline of its own, so a residual piecewise linear in ln(Ep/Eb) with its kink at 1 (and linear in ln Lc)
    # is reproduced to round-off. A spline smooth across the node misses it by up to 0.97 % (measured)
    res = lambda lam, mr, g, nu: 0.05 * np.abs(np.log(mr)) + 0.01 * np.log(g)
    ev = Atlas(synthetic_atlas(res, mr=np.logspace(-2, 2, 9)), params=PARAMS)
    rng = np.random.default_rng(4)
    lam, mr, g = (np.exp(rng.uniform(np.log(a), np.log(b), 200)) for a, b in ((0.02, 1), (0.01, 100), (0.001, 0.3)))
    nu = rng.uniform(0.1, 0.4, 200)
    exact = cf.kn(lam, mr, g, nu, params=PARAMS) * np.exp(res(lam, mr, g, nu))
    np.testing.assert_allclose(ev(lam, mr, g, nu), exact, rtol=1e-10)


def test_evaluator_follows_unequal_poisson_ratios_from_the_atlas_pairs():
    # Pairs with nu_b != nu_p (the default grid's four) fix three terms of the residual's change with
    # Delta = nu_b - nu_p at each node; a residual of exactly that form (smooth coefficients) is then followed
    # at off-grid unequal pairs to spline accuracy, where the mean's residual alone misses it by ~Delta terms.
    lam = np.array([0.02, 0.05, 0.1, 0.2, 0.4, 0.7, 1.0])
    mr = np.array([0.01, 0.1, 1.0, 10.0, 100.0])
    gap = np.array([0.001, 0.01, 0.1, 0.3])
    pairs = [(0.1, 0.1), (0.25, 0.25), (0.4, 0.4), (0.2, 0.3), (0.3, 0.2), (0.25, 0.4), (0.25, 0.1)]

    def res(lam, mr, g, nu, nub):
        d, m = nub - nu, 0.5 * (nu + nub)
        a = 0.3 + 0.1 * np.log(lam) / 4
        return 0.05 * np.sin(np.log(lam)) + 0.02 * np.log(g) + m + a * d + 0.5 * d**2 + 0.8 * d * (m - 0.25)

    grids = np.meshgrid(lam, mr, gap, indexing="ij")
    k = np.stack([cf.kn(*grids, nu, nub, params=PARAMS) * np.exp(res(*grids, nu, nub)) for nu, nub in pairs],
                 axis=-1)
    dims = ("radius_ratio", "bond_radius_ratio", "modulus_ratio", "gap_ratio", "poisson_pair")
    ds = xr.Dataset({"kn": (dims, k[None]), "kn_estimated_rel_error": (dims, np.full((1,) + k.shape, 1e-4))},
                    coords={"radius_ratio": [1.0], "bond_radius_ratio": lam, "modulus_ratio": mr, "gap_ratio": gap,
                            "poisson_pair": np.arange(len(pairs)), "poisson": ("poisson_pair", [p[0] for p in pairs]),
                            "poisson_bond": ("poisson_pair", [p[1] for p in pairs])},
                    attrs={"rtol": 1e-3, "loads_computed": "normal"})
    rng = np.random.default_rng(3)
    n = 200
    q = (np.exp(rng.uniform(np.log(a), np.log(b), n)) for a, b in ((0.02, 1), (0.01, 100), (0.001, 0.3)))
    lam_q, mr_q, g_q = q
    nu, nub = rng.uniform(0.15, 0.35, n), rng.uniform(0.15, 0.35, n)
    exact = cf.kn(lam_q, mr_q, g_q, nu, nub, params=PARAMS) * np.exp(res(lam_q, mr_q, g_q, nu, nub))
    with_pairs = np.abs(Atlas(ds, params=PARAMS)(lam_q, mr_q, g_q, nu, nub) / exact - 1)
    mean_only = np.abs(Atlas(ds.isel(poisson_pair=[0, 1, 2]), params=PARAMS)(lam_q, mr_q, g_q, nu, nub) / exact - 1)
    assert with_pairs.max() < 0.01 and with_pairs.max() < 0.2 * mean_only.max()


@pytest.mark.parametrize("name, value, domain", [
    ("bond_radius_ratio", 0.01, "[0.02, 1]"), ("modulus_ratio", 200.0, "[0.01, 100]"),
    ("gap_ratio", 1e-4, "[0.001, 0.3]"), ("poisson", 0.45, "[0.1, 0.4]")])
def test_evaluator_refuses_outside_naming_parameter_value_and_domain(name, value, domain):
    ev = Atlas(synthetic_atlas())
    point = {"bond_radius_ratio": 0.3, "modulus_ratio": 1.0, "gap_ratio": 0.01, "poisson": 0.25}
    point[name] = value
    with pytest.raises(OutsideDomain) as info:
        ev(**point)
    assert name in str(info.value) and f"{value:g}" in str(info.value) and domain in str(info.value)


def test_evaluator_refuses_in_a_cell_without_converged_values():
    ds = synthetic_atlas()
    ds["kn"][0, 2, 2, 1, 1] = np.nan  # lam 0.1, Ep/Eb 1, Lc 0.01, nu 0.25 did not converge
    ev = Atlas(ds)
    with pytest.raises(OutsideDomain, match="no converged FE value"):
        ev(0.15, 2.0, 0.02, 0.3)
    ev(0.5, 2.0, 0.02, 0.3)  # a cell away from the hole answers


def test_node_error_counts_only_the_nodes_with_a_value():
    # a ladder stopped at the dof budget leaves a NaN value beside its (large) last estimate: that node is not
    # interpolated (its cells are refused, above), so its estimate must not become every answer's error bound
    ds = synthetic_atlas()
    ds["kn_estimated_rel_error"][0, 3, 1, 2, 0] = 5e-4  # a converged node: its estimate counts
    ds["kn"][0, 2, 2, 1, 1] = np.nan
    ds["kn_estimated_rel_error"][0, 2, 2, 1, 1] = 2e-2
    assert Atlas(ds).max_node_error == 5e-4


# --- the load registry and the atlas study -------------------------------------------------------------------

def test_every_load_is_registered_for_equal_and_unequal_pairs():
    # every load of an unequal pair is the full pair's (fem.fourier_pair; its values: tests/test_fourier_pair.py)
    assert loads.available() == ("normal", "torsion", "bending", "shear", "coupling")
    from bondcontact.case import BondedPair
    from bondcontact.fem.models import resolve_model

    pair = BondedPair(bond_radius_ratio=0.5, modulus_ratio=2.0, partner_radius_ratio=2.0)
    for load in ("torsion", "bending", "shear", "coupling"):
        loads._checked(pair, load)  # no LoadUnavailable
        assert resolve_model("auto", pair, "shear" if load == "coupling" else load)[0] == "axisymmetric_pair"


GRID = {"rtol": 1e-3, "loads": ["normal", "torsion"], "bond_radius_ratios": [0.6, 0.2], "modulus_ratios": [2.0, 0.5],
        "gap_ratios": [0.07], "poisson": [0.25], "poisson_pairs": [[0.25, 0.4]], "radius_ratios": [1, 2],
        "check_points": 3, "check_seed": 1}


def test_a_registered_load_fills_its_atlas_variables(monkeypatch):
    # adding a load is one register() call: a stand-in torsion (value = the case's lambda, error 1e-4)
    monkeypatch.setitem(loads._REGISTRY, "torsion", lambda case, load, rtol: (case.bond_radius_ratio, 1e-4))
    monkeypatch.setitem(loads._REGISTRY, "normal", lambda case, load, rtol: (case.modulus_ratio, 2e-4))
    grid = atlas_study.grid_from_config(GRID)
    assert grid.computed_loads == ("normal", "torsion") and grid.computed_radius_ratios == (1.0, 2.0)
    batches = [atlas_study.solve_job(job, grid) for job in atlas_study.jobs(grid).values()]
    ds = atlas_study.merge(batches, grid)
    np.testing.assert_array_equal(ds.kt.sel(radius_ratio=2.0).isel(gap_ratio=0, poisson_pair=1, modulus_ratio=0),
                                  [0.2, 0.6])
    np.testing.assert_array_equal(ds.kn.sel(radius_ratio=1.0).isel(gap_ratio=0, poisson_pair=0, bond_radius_ratio=0),
                                  [0.5, 2.0])
    assert ds.poisson_bond.values.tolist() == [0.25, 0.4]
    assert ds.attrs["loads_computed"] == "normal, torsion" and ds.attrs["loads_not_computed"] == ""
    assert ds.attrs["radius_ratios_not_computed"] == "" and "load" in ds.wall_time.dims
    from bondcontact.output.dataset import missing_cf_attrs
    assert missing_cf_attrs(ds) == []
    assert [missing_cf_attrs(b) for b in batches] == [[]] * len(batches)  # each batch file is CF like the atlas


def test_a_load_the_model_cannot_do_is_not_computed_and_says_why(monkeypatch):
    # a load the model refuses for a case (a stand-in refusal: every registered load is computed for every pair
    # today): NaN with the model's reason, not a failure
    def refuse(case, load, rtol):
        raise loads.LoadUnavailable(f"load {load!r} for {case.label()}: stand-in refusal for an unequal pair")

    monkeypatch.setitem(loads._REGISTRY, "normal", lambda case, load, rtol: (1.0, 1e-4))
    monkeypatch.setitem(loads._REGISTRY, "bending", refuse)
    grid = atlas_study.grid_from_config({**GRID, "loads": ["normal", "bending"], "bond_radius_ratios": [0.5],
                                         "modulus_ratios": [2.0], "poisson_pairs": [], "radius_ratios": [2]})
    (job,) = atlas_study.jobs(grid).values()
    ds = atlas_study.merge([atlas_study.solve_job(job, grid)], grid)
    assert np.isnan(ds.kb).all() and np.isnan(ds.kb_converged).all() and ds.attrs["cases_not_converged"] == 0
    assert "unequal pair" in ds.attrs["not_computed"] and float(ds.kn.squeeze()) == 1.0


def test_check_points_are_off_the_grid_and_reproducible():
    grid = atlas_study.grid_from_config({**GRID, "gap_ratios": [0.01, 0.1], "poisson": [0.1, 0.4]})
    a = atlas_study.check_points(grid, 20, 3)
    assert a == atlas_study.check_points(grid, 20, 3)
    for p in a:
        assert p["bond_radius_ratio"] not in grid.bond_radius_ratios and 0.2 <= p["bond_radius_ratio"] <= 0.6
        assert p["gap_ratio"] not in grid.gap_ratios and 0.01 <= p["gap_ratio"] <= 0.1
    assert any(p["poisson"] != p["poisson_bond"] for p in a)
    # two radius ratios: each drawn point (Rj/Ri off the nodes, inside them) is followed by its twin at Rj/Ri = 1
    drawn, twins = a[0::2], a[1::2]
    assert len(a) == 40 and all(1 < p["radius_ratio"] < 2 for p in drawn)
    assert twins == [{**p, "radius_ratio": 1.0} for p in drawn]
    one = atlas_study.grid_from_config({**GRID, "gap_ratios": [0.01, 0.1], "poisson": [0.1, 0.4], "radius_ratios": [1]})
    b = atlas_study.check_points(one, 20, 3)  # one ratio: no ratio drawn, so the draws of earlier runs
    assert len(b) == 20 and all(p["radius_ratio"] == 1.0 for p in b)


def test_check_points_fill_each_rb_cell_as_wide_as_the_evaluator_sees_it():
    # Rb/Rp is drawn uniform in the evaluator's coordinate xi = ln(lam) - (1 - lam)^(1/4), so the last cell of
    # the default grid, 0.98-1, holds 0.396 / 4.907 = 8.1 % of xi's range and so of the points; drawn
    # log-uniform (as before) it held ln(1/0.98) / ln(50) = 0.52 %. 2000 points: 161 +- 12 expected
    grid = atlas_study.grid_from_config({**GRID, "bond_radius_ratios": [0.02, 0.5, 0.98, 1.0], "radius_ratios": [1]})
    lam = np.array([p["bond_radius_ratio"] for p in atlas_study.check_points(grid, 2000, 5)])
    assert lam.min() >= 0.02 and lam.max() <= 1.0
    assert 120 <= np.count_nonzero(lam > 0.98) <= 200


@pytest.mark.parametrize("edit, message", [
    ({"bond_radius_ratios": [0.2, 0.2]}, "distinct"), ({"modulus_ratios": [0.0]}, "modulus_ratio"),
    ({"loads": ["normal", "twist"]}, "unknown"), ({"radius_ratios": [0.5]}, "radius_ratio"),
    ({"poisson_pairs": [[0.25, 0.6]]}, "poisson_bond")])
def test_bad_grids_are_refused_naming_the_field(edit, message):
    with pytest.raises(ParameterError, match=message):
        atlas_study.grid_from_config({**GRID, **edit})


# --- the fit split and the DEM comparison on a synthetic atlas --------------------------------------------

def test_the_fit_never_sees_the_held_out_nodes():
    from bondcontact.studies.atlas_fit import split

    ds = synthetic_atlas()
    sets = split(ds, None)
    fit, held = sets["fit"][0], sets["held_out_nodes"][0]
    seen = set(zip(*(fit[k] for k in ("bond_radius_ratio", "modulus_ratio", "gap_ratio", "poisson"))))
    unseen = set(zip(*(held[k] for k in ("bond_radius_ratio", "modulus_ratio", "gap_ratio", "poisson"))))
    assert not seen & unseen and len(seen) + len(unseen) == ds.kn.size
    # a checkerboard: each held-out node's neighbours along the Rb axis are fit nodes
    assert abs(len(seen) - len(unseen)) <= 1


def test_fit_recovers_constants_that_made_the_data():
    # FE values made by the closed form itself with known constants: the fit must find them again
    # (errors at round-off), which checks the fit's plumbing, not the physics
    from bondcontact.studies.atlas_fit import fit_constants

    ds = synthetic_atlas(lambda *a: 0.0)
    g = np.meshgrid(ds.bond_radius_ratio, ds.modulus_ratio, ds.gap_ratio, ds.poisson, indexing="ij")
    ds["kn"].values[0] = cf.kn(*g, g[3], params=PARAMS)
    out = fit_constants(ds, None)
    assert out["errors"]["held_out_nodes"]["max_abs_rel_error"] < 1e-6


def test_dem_defaults_against_the_atlas():
    from bondcontact.studies.atlas_dem import ratios, summary_rows

    ds = synthetic_atlas()
    r = ratios(ds)
    rows = {(row["code"], row["load"]): row for row in summary_rows(r)}
    # PFC's default normal stiffness is Eb pi Rb^2/(Ri + Rj) (its bond part; deformability method, emod = Eb):
    # at lambda = 1, Ep/Eb = 1 that is pi Ep Rp / 2 against the atlas's kn Ep Rp
    i = dict(bond_radius_ratio=1.0, modulus_ratio=1.0, gap_ratio=0.01, poisson_pair=1)
    assert float(r.ratio.sel(code="pfc", load="normal", **i)) == pytest.approx(
        math.pi / 2 / float(ds.kn.sel(radius_ratio=1.0, **i)), rel=1e-12)
    assert rows[("lammps", "normal")]["n"] == 0 and "no default" in rows[("lammps", "normal")]["comment"]
    assert rows[("pfc", "torsion")]["n"] == 0 and "no torsion stiffness yet" in rows[("pfc", "torsion")]["comment"]
    assert rows[("paper_pc", "normal")]["n"] == ds.kn.size


def test_covers_says_where_the_evaluator_answers():
    ds = synthetic_atlas()
    ds["kn"][0, 2, 2, 1, 1] = np.nan
    ev = Atlas(ds, params=PARAMS)
    mask = ev.covers([0.15, 0.5, 0.01], [2.0, 2.0, 2.0], [0.02, 0.02, 0.02], [0.3, 0.3, 0.3])
    assert mask.tolist() == [False, True, False]  # a hole's cell, a good cell, outside the box
