"""The closed forms' fast path (blocks of pairs, shared terms, the caps' Gauss rule as weighted sums): same values.

``bondcontact.stiffness(method="formula")`` evaluates the closed forms block by block
(:func:`bondcontact.surrogate.api.formula_values`) with the terms the loads share computed once per block
(:class:`bondcontact.surrogate.closed_form.Terms`).  These tests hold it to the values of the code before that
change, to the public per-load functions, and the pieces it rearranged to their definitions.
"""

import math

import numpy as np
import pytest
from scipy.integrate import quad

import bondcontact
from bondcontact.surrogate import api
from bondcontact.surrogate import closed_form as cf
from bondcontact.surrogate import closed_form_lateral as cl
from bondcontact.surrogate import flexure as fx

#: (lam, beta, gap, nu, nub): a stiff and a soft bond, thin and thick gaps, a bond at the equator, nu != nu_b; two
#: of them take the flexure's substituted rule (a soft bond, eps < min(w, 0.02)), one the stiff bond's rim
POINTS = [(0.02, 0.01, 0.001, 0.1, 0.4), (0.3, 2.0, 0.01, 0.25, 0.25), (0.97, 0.05, 0.3, 0.4, 0.1),
          (0.6, 100.0, 0.001, 0.2, 0.35), (1.0, 1.0, 0.07, 0.3, 0.3), (0.1, 30.0, 0.02, 0.25, 0.25)]
#: constants inside the fits' bounds, fixed here so that a refit of the packaged ones does not move these values
ODD = {"normal": list(cf._START), "torsion": [0.7, 0.3, 2.0, 0.1, 0.7], "bending": [1.4, -0.5, 0.9, 3.0, 0.03, 1.2],
       "shear": [0.6, 0.8, 1.3, 1.5, 0.2, 0.4]}
#: the values at POINTS with ODD from the code before the fast path (commit 191d7b4: ``kn`` and
#: ``closed_form_lateral.evaluate`` on these arrays); the normal load's from its closed form as changed on branch
#: closed-form-kn (issue 14 item 2: the stiff side's bonded punch, the rim's reach, the loaded zone's gap, the lens's
#: local confinement, the truncated sphere's Poisson fade and confinement) and again on branch kn-form (the uniform
#: load's psi and fade at Ep ~ Eb, the contrasts as lateral-strain mismatch, the rim in ln(Ep/Eb), the sphere's
#: confinement power, a soft bond's psi exponent; 21 constants) and on branch h20-kn (a soft bond's loaded radius the
#: half-space's rigid-punch radius under the lens's pressure, the gap's widening dropped; 20 constants, so ODD is
#: _START without gap_spheres; the kn-form formula gave 0.0218813, 0.311916, 5.04421, 0.136884, 1.51768, 0.0326836)
#: and on branch h21-kn (the lens's contrast at the sphere's face, a half-space's stretching it where the bond is
#: small; the lens's slope floored at its thin centre; the rim's reach in the sphere's M/G, in the dead Poisson fade's
#: slot; the h20-kn formula gave 0.0218808, 0.305890, 5.04282, 0.126968, 1.51768, 0.0326930) and on branch h22-kn
#: (a bond of another Poisson ratio drags the sphere's face, Terms.face_drag; the bonded punch's gain times the
#: disc's membrane rigidity rho/(1 + rho); 21 constants, ODD is _START with plate_rigidity 1; the caps under a soft
#: bond a half-space's (1 - nu^2) as deep as they are against the loaded radius: the h21-kn formula gave 0.0218808,
#: 0.307929, 5.28531, 0.127258, 1.51768, 0.0326415, the face drag alone 0.0218919, 0.307929, 5.28296, 0.128002,
#: 1.51768, 0.0326415, with the disc's rigidity 0.0216653, 0.307929, 5.28205, 0.128002, 1.51768, 0.0326415) and on
#: branch h23-kn (the load spreading in the caps as a cone, a/(a + kappa w), cap_spread in cap_factor's slot and with
#: its start 0.8; the h22-kn formula gave 0.0216653, 0.307944, 5.28205, 0.128326, 1.51768, 0.0326418),
#: ``kn`` pair by pair with scalar inputs, the per-pair path (the closed-form-kn formula gave 0.0218813, 0.313119,
#: 4.17439, 0.136849, 1.51768, 0.0326841; the one before it 0.0218771, 0.308508, 2.92483, 0.139863, 1.51768,
#: 0.0328265); torsion's and bending's with psi in the truncated sphere's height s_a instead of 1 - lambda
#: (``closed_form_lateral.PSI_VARIABLE``): the values before that change are BEFORE_ONE_MINUS_LAMBDA, from which
#: test_psi_in_the_height_changes_only_the_spheres derives these
BEFORE = {
    "normal": [0.021665338322519493, 0.30784388307221167, 5.282050506431299, 0.13320750698275188, 1.517677610429852,
               0.03261914671354609],
    "torsion": [9.570676190783803e-06, 0.014303411062976126, 1.3815148928433472, 0.003738216254459974,
                0.2918610789288176, 7.323280390428036e-05],
    "bending": [5.424497258892426e-06, 0.015109774357074121, 4.043045586989465, 0.006761946372142051,
                0.3794194026074629, 9.81590864565991e-05],
    "shear": [0.018970126109508358, 0.20983649484981642, 1.4143921721283137, 0.05331456957175144,
              0.4118851971575136, 0.015761123516015912],
}

#: torsion's and bending's values at POINTS with ODD while their psi was (1 - lambda)**p0 (1 + p1 lambda (1 - lambda))
BEFORE_ONE_MINUS_LAMBDA = {
    "torsion": [9.705772812377839e-06, 0.016079996107269543, 2.7337872285819738, 0.003762484134900594,
                0.2918610789288177, 7.359788394626389e-05],
    "bending": [5.576896542078119e-06, 0.01897727791995017, 11.206674990879776, 0.006858438944545893,
                0.379419402607463, 9.980623747402154e-05],
}


@pytest.mark.parametrize("load", ["torsion", "bending"])
def test_psi_in_the_height_changes_only_the_spheres(load):
    # 1/k = spheres + 1/core with spheres = 2 C_punch psi (torsion, bending): moving psi's variable from
    # 1 - lambda to s_a = sqrt(1 - lambda^2) adds 2 C_punch (psi_new - psi_old) to 1/k and changes nothing else
    # (round-off on values of order one: 1e-13 as the other pins; 4.4e-16 measured)
    assert cl.PSI_VARIABLE[load] == "height"
    p = ODD[load]
    lam, beta, gap, nu, nub = (np.array(c) for c in zip(*POINTS))
    sa = np.sqrt(1.0 - lam**2)
    psi_old = (1.0 - lam) ** p[0] * (1.0 + p[1] * lam * (1.0 - lam))
    psi_new = sa ** p[0] * (1.0 + p[1] * lam * sa)
    spheres_change = 2.0 * cl.punch_compliance(load, lam, nu) * (psi_new - psi_old)
    inverse = 1.0 / np.array(BEFORE_ONE_MINUS_LAMBDA[load]) + spheres_change
    np.testing.assert_allclose(cl.evaluate(load, p, lam, beta, gap, nu, nub), 1.0 / inverse, rtol=1e-13, atol=0)


def random_pairs(n: int, seed: int = 3):
    """``n`` pairs log-uniform over the closed forms' domain (both sides of Ep = Eb, every psi_n group)."""
    rng = np.random.default_rng(seed)
    log = lambda lo, hi: np.exp(rng.uniform(np.log(lo), np.log(hi), n))  # noqa: E731
    return log(0.02, 1.0), log(0.01, 100.0), log(0.001, 0.3), rng.uniform(0.1, 0.4, n), rng.uniform(0.1, 0.4, n)


@pytest.mark.parametrize("load", ["normal", *cl.LOADS])
def test_values_are_those_of_the_code_before(load):
    # the same formulas and constants: the fast path reorders a few sums of positive terms (the caps' rule), so
    # round-off only; 1e-13 is the bound set on the change (measured 1.1e-15 on the benchmark's 1e6 pairs)
    a = [np.array(c) for c in zip(*POINTS)]
    new = cf.kn(*a, params=ODD[load]) if load == "normal" else cl.evaluate(load, ODD[load], *a)
    np.testing.assert_allclose(new, BEFORE[load], rtol=1e-13, atol=0)
    np.testing.assert_allclose(api.formula_values({load: ODD[load]}, *a)[load], BEFORE[load], rtol=1e-13, atol=0)


def test_blocks_are_one_call_and_every_pair_alone():
    # blocks of 7 pairs (many partial blocks and flexure sub-blocks), the default blocks, and each load's public
    # function on the whole array, pair by pair for a few: elementwise arithmetic, so the same numbers up to the
    # matrix product's summation order and psi_n's step count per group (both round-off: 1e-13)
    a = random_pairs(3000)
    default = api.formula_values(ODD, *a)
    small = api.formula_values(ODD, *a, block=7)
    for load in ODD:
        whole = cf.kn(*a, params=ODD[load]) if load == "normal" else cl.evaluate(load, ODD[load], *a)
        np.testing.assert_allclose(default[load], whole, rtol=1e-13, atol=0)
        np.testing.assert_allclose(small[load], whole, rtol=1e-13, atol=0)
        for i in range(0, 3000, 331):
            one = [float(v[i]) for v in a]
            alone = cf.kn(*one, params=ODD[load]) if load == "normal" else cl.evaluate(load, ODD[load], *one)
            assert float(alone) == pytest.approx(whole[i], rel=1e-13)


def test_shapes_and_all_soft_or_all_stiff_blocks():
    # a 2-D grid keeps its shape; a block of only stiff or only soft bonds takes the branches without gathers
    lam, beta, gap, nu, nub = (v.reshape(20, 15) for v in random_pairs(300, seed=5))
    out = api.formula_values(ODD, lam, beta, gap, nu, nub)
    assert all(v.shape == (20, 15) for v in out.values())
    for b in (np.full_like(beta, 0.05), np.full_like(beta, 50.0)):
        out = api.formula_values(ODD, lam, b, gap, nu, nub, block=64)
        for load in cl.LOADS:
            np.testing.assert_allclose(out[load], cl.evaluate(load, ODD[load], lam, b, gap, nu, nub), rtol=1e-13)


def test_stiffness_across_block_boundaries_is_the_closed_forms_in_si():
    # more pairs than a block: the SI values are the normalised closed forms times E R^p (the JSON's units), the
    # coupling -(1 + g/2) ks R^2 (statics); the same arithmetic, so to round-off
    n = api.BLOCK + 1001
    lam, beta, gap, nu, _ = random_pairs(n, seed=11)
    R, E = np.full(n, 0.005), np.full(n, 7e10)
    out = bondcontact.stiffness(radius_i=R, modulus_i=E, bond_modulus=E / beta, gap=gap * R, bond_radius_ratio=lam,
                                poisson_i=0.25, method="formula")["stiffness"]
    a = (lam, beta, gap, 0.25, 0.25)
    kn = cf.kn(*a, params=[cf.constants()["closed_form"]["constants"][k] for k in cf.PARAMETER_NAMES])
    np.testing.assert_allclose(out["normal"]["value"], kn * E * R, rtol=1e-13)
    for load, power in (("torsion", 3), ("bending", 3), ("shear", 1)):
        k = cl.evaluate(load, cl.constants(load), *a)
        np.testing.assert_allclose(out[load]["value"], k * E * R**power, rtol=1e-13)
    ks = cl.evaluate("shear", cl.constants("shear"), *a)
    np.testing.assert_allclose(out["lateral_matrix"]["coupling"], -(1 + gap / 2) * ks * E * R**2, rtol=1e-13)


def test_psi_n_in_every_group_is_the_integral():
    # psi_n(u) = int_0^1 t^n/(1 + u t) dt by adaptive quadrature (its own tolerance 1e-13), for u in every group
    # of the downward recurrence (|u| < 0.1, < 0.25, < 0.5) and above, mixed in one call; the recurrences' round-off
    # is ~1e-15 (measured 1.3e-15)
    u = np.array([0.0, 1e-9, -0.05, 0.09, 0.1, -0.2, 0.249, 0.25, -0.4, 0.499, 0.5, -0.7, 0.9, 3.0, -0.99])
    p = cl.psi_n(u)
    for i, ui in enumerate(u):
        for n in range(4):
            exact = quad(lambda t: t**n / (1 + ui * t), 0, 1, epsabs=0, epsrel=1e-13)[0]
            assert p[n][i] == pytest.approx(exact, rel=1e-12), (ui, n)
    # n_max = 1 (the shear's weight 0) gives the same psi_0, psi_1
    for n, v in enumerate(cl.psi_n(u, 1)):
        np.testing.assert_allclose(v, p[n], rtol=1e-15, atol=0)


@pytest.mark.parametrize("from_zero", [True, False])
def test_caps_rule_is_the_48_point_gauss_rule(from_zero):
    # the rule rearranged (numerator expanded, three weighted sums of 1/(a + b q^2)) against its definition, the
    # 48-point Gauss-Legendre sum of (g/2 + x)^2/(a + b q^2) node by node, over the caps (x in [0, w] or, above the
    # substituted part, [min(w, 0.02), w], where q <= lam^2 and so a + b q^2 >= lam^4 min(Eb, 1) > 0): positive
    # terms reordered, round-off
    rng = np.random.default_rng(7)
    n = 2500  # more than a sub-block
    lam = np.exp(rng.uniform(np.log(0.02), 0.0, n))
    half = 0.5 * np.exp(rng.uniform(np.log(0.001), np.log(0.3), n))
    Eb = np.exp(rng.uniform(np.log(0.01), np.log(100.0), n))
    w = lam**2 / (1.0 + np.sqrt(1.0 - lam**2))
    a, b = Eb * lam**4, 1.0 - Eb
    lo = np.zeros(n) if from_zero else np.minimum(w, 0.02)
    h = w - lo
    x = lo + fx._GL_X[:, None] * h
    q = x * (2.0 - x)
    exact = h * np.sum(fx._GL_W[:, None] * (half + x) ** 2 / (a + b * q * q), axis=0)
    got = fx._gauss_x(None if from_zero else lo, h, a, b, half)
    np.testing.assert_allclose(got, exact, rtol=1e-13, atol=0)


@pytest.mark.parametrize("gap", [0.001, 0.07, 0.3])
def test_flexure_of_the_homogeneous_cylinder_is_the_beam(gap):
    # lambda = 1, Eb = 1: EI = pi/4 along the whole core of length L = 2 + g, so 2 int_0^{L/2} z^2 dz / EI =
    # L^3/(12 EI) exactly (the rule integrates the quadratic exactly)
    L = 2.0 + gap
    assert float(cl.flexure_compliance(1.0, gap, 1.0)) == pytest.approx(L**3 / (12 * math.pi / 4), rel=1e-13)
