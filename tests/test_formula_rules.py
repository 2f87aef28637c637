"""The closed forms' rules as rearranged for speed, against their definitions (round-off only).

``psi_n`` below |u| = 1/2 by a 12-point Gauss rule, the flexure's substituted rule with 4 b eps^2 = a folded in,
and the shear sharing the torsion's psi_n where nu_b = nu_p (``Terms.same_poisson``), the lens's nodes by their
symmetry: each the same function as the form it replaced, to round-off.
"""

import numpy as np

from bondcontact.surrogate import closed_form_lateral as cl
from bondcontact.surrogate import flexure as fx
from bondcontact.surrogate.terms import Terms


def log_uniform(rng, lo, hi, n):
    return np.exp(rng.uniform(np.log(lo), np.log(hi), n))


def test_psi_n_below_half_is_the_series():
    # psi_n(u) = sum_k (-u)^k/(n + k + 1), summed in extended precision (90 terms: 0.5^90 ~ 1e-27) at 4001 u
    # across (-1/2, 1/2); the rule's truncation is < 1e-18 (closed_form_lateral._PSI_X's comment), its round-off
    # measured 4.4e-16 here, so 1e-15 (a few ulp of a sum of 12 positive terms)
    u = np.linspace(-0.4999999, 0.4999999, 4001)
    x = u.astype(np.longdouble)
    got = cl.psi_n(u)
    for n in range(4):
        acc = np.zeros_like(x)
        for k in range(90, -1, -1):
            acc = acc * (-x) + np.longdouble(1) / (n + k + 1)
        np.testing.assert_allclose(got[n], acc.astype(float), rtol=1e-15, atol=0)


def test_substituted_flexure_rule_is_its_definition():
    # soft bonds whose caps' peak takes the substitution x = eps tan(phi) (eps < min(w, 0.02)): the compliance
    # from the rule written node by node as defined, (1 + t^2)(x + g/2)^2/(a + b q^2) with x = eps t, q = x (2 - x),
    # plus the plain rule above the split and the bond below g/2; the code folds 4 b eps^2 = a into the
    # denominator, round-off only (measured 8.9e-16; 1e-13 as the rearranged rules of tests/test_formula_blocks.py)
    rng = np.random.default_rng(17)
    # Eb down to 1e-4 (Ep/Eb 1e4, beyond the atlas's 100): there the peak narrows below a tenth of the split and
    # the 48-point rule is used
    lam, gap, Eb = (log_uniform(rng, lo, hi, 4000) for lo, hi in ((0.02, 1.0), (0.001, 0.3), (1e-4, 0.5)))
    w = lam**2 / (1.0 + np.sqrt(1.0 - lam**2))
    a, b, half = Eb * lam**4, 1.0 - Eb, 0.5 * gap
    eps = 0.5 * np.sqrt(a / b)
    keep = eps < np.minimum(w, fx._SPLIT)
    assert keep.sum() > 1000 and (w[keep] > fx._SPLIT).any() and (w[keep] <= fx._SPLIT).any()
    lam, gap, Eb, w, a, b, half, eps = (v[keep] for v in (lam, gap, Eb, w, a, b, half, eps))
    split = np.minimum(w, fx._SPLIT)
    # the rule: 24 points where the peak is at least a tenth of the split wide, 48 below (flexure._RULES)
    near = eps >= fx._PEAK_WIDE * split
    assert near.any() and (~near).any()
    sub = np.empty(lam.size)
    for sel, rule in ((near, fx._RULE_PEAKED), (~near, fx._RULE_STIFF)):
        X, W = rule.x[:, None], rule.w[:, None]
        top = np.arctan(split[sel] / eps[sel])
        t = np.tan(X * top)
        x = eps[sel] * t
        q = x * (2.0 - x)
        sub[sel] = top * eps[sel] * np.sum(W * (1.0 + t * t) * (x + half[sel]) ** 2 / (a[sel] + b[sel] * q * q), axis=0)
        h = w[sel] - split[sel]
        x = split[sel] + X * h
        q = x * (2.0 - x)
        sub[sel] += h * np.sum(W * (half[sel] + x) ** 2 / (a[sel] + b[sel] * q * q), axis=0)
    I0 = np.pi / 4.0
    expected = 2.0 * sub / I0 + 2.0 * half**3 / (3.0 * I0 * a)
    np.testing.assert_allclose(fx.flexure_flat(lam, w, gap, Eb), expected, rtol=1e-13, atol=0)


def test_shared_poisson_terms_are_the_general_ones():
    # nu_b = nu_p: the shear takes the torsion's psi_n (its columns' u depends on M_b/M_p alone) and the bond's
    # M_b, kappa are the spheres'; forcing the general path on the same pairs gives the same loads to round-off
    # (the two u differ in their last bits: measured 1.1e-15 on the shear, torsion and bending bitwise the same;
    # 1e-13 as the rearranged rules of tests/test_formula_blocks.py)
    rng = np.random.default_rng(23)
    lam, beta, gap = (log_uniform(rng, lo, hi, 5000) for lo, hi in ((0.02, 1.0), (0.01, 100.0), (0.001, 0.3)))
    nu = rng.uniform(0.1, 0.4, 5000)
    params = {"torsion": [0.7, 0.3, 2.0, 0.1, 0.7], "bending": [1.4, -0.5, 0.9, 3.0, 0.03, 1.2],
              "shear": [0.6, 0.8, 1.3, 1.5, 0.2, 0.4]}
    shared, general = Terms(lam, beta, gap, nu, nu.copy()), Terms(lam, beta, gap, nu, nu.copy())
    general.__dict__["same_poisson"] = False  # the cached property, as for nu_b != nu_p
    assert shared.same_poisson
    for load, p in params.items():
        p = np.asarray(p)
        np.testing.assert_allclose(cl.evaluate_block(load, p, shared), cl.evaluate_block(load, p, general),
                                   rtol=1e-13, atol=0)


def test_lens_nodes_by_symmetry_are_the_exps():
    # local_confinement's nodes 1 + r^2/g = (1 + X)^u, X = lam^2/g: the last three as (1 + X) over the first three,
    # mirrored (u_j + u_5-j = 1), against the same function with every node's exp (the code before), on soft pairs
    # of the whole domain with nu_b != nu_p: round-off only (measured 4.4e-16; 1e-13 as the other rearranged rules)
    from bondcontact.surrogate import lens

    rng = np.random.default_rng(29)
    lam, beta, gap = (log_uniform(rng, lo, hi, 5000) for lo, hi in ((0.02, 1.0), (1.0, 100.0), (0.001, 0.3)))
    nu, nub = rng.uniform(0.1, 0.4, 5000), rng.uniform(0.1, 0.4, 5000)
    t = Terms(lam, beta, gap, nu, nub)
    shape, gradient, spheres, eta = 1.3, 0.4, 2.0, 0.8
    R, f_mean = lens.local_confinement(shape, gradient, spheres, t, eta, t.bond_contrast)
    k = np.flatnonzero(t.bond_contrast != 0)
    assert 1000 < k.size < 5000 and np.all(R[np.flatnonzero(t.bond_contrast == 0)] == 1.0)
    R_exp, f_exp = lens._confined(shape, gradient, spheres, t, eta, t.bond_contrast, k, lens._GAUSS_X, lens._GAUSS_W,
                                  mirrored=False)
    np.testing.assert_allclose(R[k], R_exp, rtol=1e-13, atol=0)
    np.testing.assert_allclose(f_mean[k], f_exp, rtol=1e-13, atol=0)


def test_fewer_gauss_points_where_the_integrand_allows_keep_the_48_point_values():
    # flexure._RULES: 16, 24 or 32 points where the caps' integrand is smooth enough, 48 elsewhere; designed to stay
    # within 1e-9 of the 48-point rule everywhere in the atlas's box (measured 8.4e-10 on 4e5 pairs), so 2e-9 on
    # other draws here, with Rb/Rp = 1 and Eb = 1 and 4 (the classes' edges) among them
    rng = np.random.default_rng(29)
    lam, gap = (log_uniform(rng, lo, hi, 60000) for lo, hi in ((0.02, 1.0), (0.001, 0.3)))
    Eb = 1.0 / log_uniform(rng, 0.01, 100.0, 60000)
    lam[:500], Eb[500:1000], Eb[1000:1500] = 1.0, 1.0, fx._STIFF_MILD
    w = lam**2 / (1.0 + np.sqrt(1.0 - lam**2))
    a, b, half = Eb * lam**4, 1.0 - Eb, 0.5 * gap
    eps = np.where(b > 0, 0.5 * np.sqrt(a / np.where(b > 0, b, 1.0)), np.inf)
    peaked = eps < np.minimum(w, fx._SPLIT)
    caps = np.empty(lam.size)
    caps[~peaked] = fx._gauss_x(None, w[~peaked], a[~peaked], b[~peaked], half[~peaked], fx._RULE_STIFF)
    caps[peaked] = fx._substituted(w[peaked], half[peaked], a[peaked], b[peaked], eps[peaked], fx._RULE_STIFF)
    I0 = np.pi / 4.0
    all48 = 2.0 * caps / I0 + 2.0 * half**3 / (3.0 * I0 * a)
    got = fx.flexure_flat(lam, w, gap, Eb)
    assert np.max(np.abs(got / all48 - 1.0)) < 2e-9
    assert np.any(got != all48)  # the fewer points are used
