r"""The flexure of the shear load's core held at both ends (:func:`flexure_compliance`), split from
:mod:`bondcontact.surrogate.closed_form_lateral` (which re-exports it): the caps' part by Gauss-Legendre in
:math:`x` (16 to 48 points by the integrand, :data:`_RULES`), or, for a soft bond, in :math:`\varphi` with
:math:`x = \epsilon\tan\varphi`, the tangent at the nodes by
:func:`_tan_double` (round-off of ``np.tan``'s, at about half its cost).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .confinement import shaped
from .terms import edge

__all__ = ["flexure_compliance", "flexure_flat"]

#: where :func:`flexure_compliance` passes from the substituted to the plain Gauss rule (x = 0.02: the caps'
#: radius r_*^2 = x (2 - x) is 2x to 1 %, so the substitution x = eps tan(phi) fits the peak there)
_SPLIT = 0.02


class _Rule(NamedTuple):
    """An n-point Gauss-Legendre rule on [0, 1]: nodes ``x``, weights ``w``; the weights times 1, xi, xi^2 (rows, for
    :func:`_gauss_x`), half the nodes as a column (the substituted rule's phi/2), and the quartic Bernstein basis
    C(4, k) xi^k (1 - xi)^(4 - k) at the nodes, transposed (rows k = 0..4: :func:`_gauss_x`'s denominator, one
    matrix product)."""

    x: np.ndarray
    w: np.ndarray
    wx: np.ndarray
    xc_half: np.ndarray
    bernstein_t: np.ndarray


def _rule(n: int) -> _Rule:
    x, w = np.polynomial.legendre.leggauss(n)
    x, w = 0.5 * (x + 1.0), 0.5 * w
    bernstein = np.stack([math.comb(4, k) * x**k * (1.0 - x) ** (4 - k) for k in range(5)], axis=1)
    return _Rule(x, w, np.stack([w, w * x, w * x**2]), 0.5 * x[:, None], np.ascontiguousarray(bernstein.T))


#: the rules of :func:`flexure_flat`, by the caps' integrand: the fewest points whose error against a 160-point rule,
#: measured on 3e5 pairs drawn log-uniform in the atlas's box (Rb/Rp 0.02-1 with 6000 at 0.99-1, Ep/Eb 0.01-100,
#: Lc/Rp 0.001-0.3), is below 1e-9, so that the values are the 48-point rule's to that. A stiff bond (Eb > 1) puts
#: a pole of 1/(a + b q^2) beyond the caps' top at q^2 = lam^4 Eb/(Eb - 1): up to Eb = 4 (q^2 >= 4/3 lam^4) 16
#: points hold 5.8e-11; beyond, the pole closes in (48 points 1.5e-6 at Eb = 100, as before: :data:`_STIFF_MILD`).
#: A soft bond whose peak the substitution does not take, 32 points (3.4e-10); one it takes, 24 in phi and
#: above the split (9.5e-10).
_RULES = {n: _rule(n) for n in (16, 24, 32, 48)}
_RULE_STIFF, _RULE_STIFF_MILD, _RULE_SOFT, _RULE_PEAKED = _RULES[48], _RULES[16], _RULES[32], _RULES[24]
#: the stiff bonds (Eb = Eb/Ep here) up to which :data:`_RULE_STIFF_MILD` is used
_STIFF_MILD = 4.0
#: the peak's width eps over the caps' reach w (plain rule) or the substitution's split (substituted rule) from
#: which the soft and the substituted rules are used; narrower (Ep/Eb beyond the atlas's 100), the 48-point rule, as
#: before (on 4e5 pairs with Ep/Eb to 1e4, Lc/Rp to 1e-5, Rb/Rp to 1e-3: 32 points 9.6e-7 and 24 points 9.4e-3
#: below these widths, 48 points 1.4e-9 and 9.4e-6). In the atlas's box every value is the 48-point rule's within
#: 8.4e-10; in that wider box, where the closed forms are not fitted and the API refuses them, within 4.5e-7
_SOFT_WIDE, _PEAK_WIDE = 0.05, 0.1
#: the 48-point rule's nodes and weights (the stiff bonds'; the tests' definition of the rearranged rules)
_GL_X, _GL_W = _RULE_STIFF.x, _RULE_STIFF.w


def flexure_compliance(lam, gap, Eb) -> np.ndarray:
    r"""Flexural compliance of the core held at both ends (E_p = 1): :math:`2\int_0^{L_c/2}\zeta^2\,d\zeta/EI(\zeta)`.

    A translation with both ends' rotations held bends the core antisymmetrically about the mid-plane
    (moment :math:`Q\zeta` at height :math:`\zeta`), so each layer's flexure weighs with :math:`\zeta^2` (for a
    uniform beam, :math:`L^3/(12EI)`).  At height :math:`\zeta` the section (radius :math:`\lambda`) is bond
    outside the caps' radius :math:`r_*`, :math:`r_*^2 = x(2-x)`, :math:`x = \zeta - g/2` (the sphere's surface):
    :math:`EI = \tfrac\pi4 (E_b\lambda^4 + (1 - E_b) r_*^4)`; below :math:`g/2` it is bond alone.  The caps'
    part by Gauss-Legendre (16 to 48 points by the integrand: :data:`_RULES`), in :math:`x` (a polynomial over a
    quartic: exact for the homogeneous cylinder) or, for a soft bond, in :math:`\varphi` with
    :math:`x = \epsilon\tan\varphi` up to :data:`_SPLIT`, :math:`\epsilon = \lambda^2\sqrt{E_b/(1-E_b)}/2`,
    which resolves the bond-dominated peak at the caps' tips (against adaptive quadrature: 7e-6 at worst over the
    atlas's box).
    """
    lam, gap, Eb = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (lam, gap, Eb)))
    _, _, w = edge(np.ravel(lam))
    return shaped(flexure_flat(np.ravel(lam), w, np.ravel(gap), np.ravel(Eb)), lam.shape)


#: pairs per sub-block of :func:`_gauss_x` and the substituted rule: (48, _SUB) temporaries stay in the cache
_SUB = 1024


def _gauss_x(lo, h, a, b, half, rule: _Rule = _RULE_STIFF):
    r"""Gauss-Legendre (``rule``, default 48 points) of the caps' part :math:`\int (g/2 + x)^2/(a + b\,q^2)\,dx`,
    :math:`q = x(2-x)`, on [lo, lo + h] (``lo`` None for 0), the nodes of a sub-block of pairs at once.

    With :math:`x = l + \xi h` (:math:`\xi` the nodes on [0, 1], :math:`H = g/2 + l`) the numerator is
    :math:`H^2 + 2Hh\,\xi + h^2\xi^2`, so only :math:`1/(a + b q^2)` is evaluated node by node and the rule is
    three weighted sums of it, :math:`\sum w\,\xi^k/(a + bq^2)` (k = 0, 1, 2), one matrix product.  The
    denominator is a quartic in :math:`\xi`, so it too is one matrix product, of the nodes' Bernstein basis
    :math:`B_k(\xi)` with its coefficients: :math:`q = c_0 B_0 + c_1 B_1 + c_2 B_2` (degree 2: :math:`c_0 = q(l)`,
    :math:`c_1 = c_0 + h(1 - l)`, :math:`c_2 = q(l + h)`), so :math:`q^2` has :math:`d = (c_0^2, c_0c_1, (2c_1^2 +
    c_0c_2)/3, c_1c_2, c_2^2)` and, the basis summing to 1, :math:`a + bq^2 = \sum_k (a + b d_k) B_k`.  Every
    :math:`d_k` lies in [0, :math:`q(l+h)^2`] and :math:`a + b\,q^2 = E_b(\lambda^4 - q^2) + q^2` with :math:`q \le
    \lambda^2` in the caps, so every term of both products is positive: no cancellation beyond that of
    :math:`a + b\,d_k` itself (the same as the node-by-node :math:`a + b\,q^2`'s)."""
    c0 = 0.0 if lo is None else lo * (2.0 - lo)
    c1 = h if lo is None else c0 + h * (1.0 - lo)
    end = h if lo is None else lo + h
    c2 = end * (2.0 - end)
    # the pairs along the rows: (pairs, 5) @ (5, 48) runs ~3 times faster in BLAS than (48, 5) @ (5, pairs)
    coef = np.empty((h.size, 5))
    for k, d in enumerate((c0 * c0, c0 * c1, (2.0 * c1 * c1 + c0 * c2) / 3.0, c1 * c2, c2 * c2)):
        np.multiply(b, d, out=coef[:, k])
        coef[:, k] += a
    out = np.empty(h.size)
    m = min(_SUB, h.size)
    den, sums = np.empty((m, rule.x.size)), np.empty((3, m))
    H = half if lo is None else half + lo
    for s in range(0, h.size, _SUB):
        e = min(s + _SUB, h.size)
        ds, ss = den[:e - s], sums[:, :e - s]
        np.matmul(coef[s:e], rule.bernstein_t, out=ds)
        np.divide(1.0, ds, out=ds)  # the same quotients as np.reciprocal's, at half its cost
        np.matmul(rule.wx, ds.T, out=ss)
        hh, Hh = h[s:e], H[s:e]
        # H^2 S0 + 2 H h S1 + h^2 S2, times h
        ss[0] *= Hh * Hh
        ss[1] *= 2.0 * Hh * hh
        ss[2] *= hh * hh
        np.sum(ss, axis=0, out=out[s:e])
    out *= h
    return out


#: Cephes' tan.c (S. L. Moshier) rational tan(h) = h + h z P(z)/Q(z), z = h^2, on [0, pi/4] (Q monic): relative
#: error 2.2e-16 there
_TAN_P = (-1.30936939181383777646e4, 1.15351664838587416140e6, -1.79565251976484877988e7)
_TAN_Q = (1.36812963470692954678e4, -1.32089234440210967447e6, 2.50083801823357915839e7, -5.38695755929454629881e7)


def _tan_double(h, z, p, q) -> None:
    r""":math:`\tan(2h)/2` in place of ``h`` (in [0, pi/4); ``z``, ``p``, ``q`` scratch of its shape): from
    :math:`\tan h = A/Q`, :math:`A = h(Q + zP)` (:data:`_TAN_P`, :data:`_TAN_Q`), as :math:`AQ/((Q - A)(Q + A))`
    (half the tangent: :func:`flexure_flat` takes the 2 into its scale, exactly, a pass fewer), one division
    and no range reduction for the substituted rule's angles :math:`2h` in [0, pi/2), at less than half the cost
    of ``np.tan`` (which has no SIMD loop for float64 on AVX2).  Within 4e-14 of ``np.tan`` at the nodes: the
    doubling's conditioning :math:`1/(\pi/2 - 2h)`, the top node's :math:`\pi/2 - 2h \ge 9\cdot10^{-4}`,
    ``np.tan``'s own there for an argument rounded to the last bit."""
    np.multiply(h, h, out=z)
    np.add(z, _TAN_Q[0], out=q)  # Q(z), by Horner
    for c in _TAN_Q[1:]:
        q *= z
        q += c
    np.multiply(z, _TAN_P[0], out=p)  # z P(z)
    for c in _TAN_P[1:]:
        p += c
        p *= z
    p += q
    p *= h  # A
    np.add(q, p, out=z)
    np.multiply(p, q, out=h)
    q -= p
    q *= z
    h /= q


def flexure_flat(lam, w, gap, Eb):
    """:func:`flexure_compliance` on flat arrays, with w = 1 - s_a given."""
    I0 = np.pi / 4.0
    # integer powers as products: np.power's float64 loop costs ~18 ns a point here, a product 0.4
    lam4 = lam * lam
    lam4 *= lam4
    a, b = Eb * lam4, 1.0 - Eb
    half = 0.5 * gap
    bond = 2.0 * (half * half * half) / (3.0 * I0 * a)
    soft = np.flatnonzero(b > 0)  # eps = inf elsewhere
    eps = 0.5 * np.sqrt(a.take(soft) / b.take(soft))
    peaked = np.flatnonzero(eps < np.minimum(w.take(soft), _SPLIT))
    pk = soft.take(peaked)
    caps = np.empty(lam.shape)
    if pk.size < lam.size:  # the plain rule in x, its points by the integrand (_RULES)
        rest = np.ones(lam.shape, dtype=bool)
        rest[pk] = False
        # a soft bond's peak, of width eps at the caps' tip, is wide enough for the soft rule where eps >= w/20
        wide = np.ones(lam.shape, dtype=bool)
        wide[soft] = eps >= _SOFT_WIDE * w.take(soft)
        hard = (Eb > _STIFF_MILD) | ((b > 0) & ~wide)
        for mask, rule in ((rest & hard, _RULE_STIFF), (rest & ~hard & (b < 0), _RULE_STIFF_MILD),
                           (rest & ~hard & (b >= 0), _RULE_SOFT)):
            k = np.flatnonzero(mask)
            if k.size:
                caps[k] = _gauss_x(None, w.take(k), a.take(k), b.take(k), half.take(k), rule)
    if pk.size:  # a soft bond: x = eps tan(phi) on [0, x_split], where the peak is; Gauss in x above it
        e_ = eps.take(peaked)
        near = e_ >= _PEAK_WIDE * np.minimum(w.take(pk), _SPLIT)  # the peak wide enough for the 24-point rule
        for sel, rule in ((np.flatnonzero(near), _RULE_PEAKED), (np.flatnonzero(~near), _RULE_STIFF)):
            if sel.size:
                k = pk.take(sel)
                caps[k] = _substituted(w.take(k), half.take(k), a.take(k), b.take(k), e_.take(sel), rule)
    caps *= 2.0
    caps /= I0
    caps += bond
    return caps


def _substituted(w_, half_, a_, b_, e_, rule: _Rule) -> np.ndarray:
    """The caps' part of soft bonds whose peak the substitution x = eps tan(phi) takes (:func:`flexure_flat`):
    ``rule`` in phi on [0, x_split], the plain rule in x above it."""
    split = np.minimum(w_, _SPLIT)
    top = np.arctan(split / e_)
    # with t = tan(phi), dx = eps (1 + t^2) dphi, (x + g/2)^2 = eps^2 (t + r)^2 (r = g/(2 eps)) and, as
    # 4 b eps^2 = a, a + b q^2 = a (1 + (t - (eps/2) t^2)^2): the integrand over eps^3/a
    # the integrand over 4, in tau = t/2 (the halves, quarters and 4 below are exact: the same values, in one pass
    # fewer): (1 + t^2)/4 = tau^2 + 1/4, (t - c t^2)/2 = tau - e tau^2 (c = eps/2), (t + r)/2 = tau + r/2
    r_half = 0.5 * (half_ / e_)
    sub = np.empty(top.shape)
    buf = np.empty((4, rule.x.size, min(_SUB, top.size)))
    for s in range(0, top.size, _SUB):
        e = min(s + _SUB, top.size)
        t, t2, num, scratch = buf[:, :, :e - s]
        np.multiply(rule.xc_half, top[s:e], out=t)  # phi/2 (exactly half of phi = xi top)
        _tan_double(t, t2, num, scratch)  # tau = tan(phi)/2
        np.multiply(t, t, out=t2)
        np.add(t2, 0.25, out=num)  # (1/cos^2)/4 = (1 + tan^2)/4
        t2 *= e_[s:e]
        np.subtract(t, t2, out=t2)
        t2 *= t2
        t2 += 0.25
        t += r_half[s:e]
        t *= t
        num *= t
        num /= t2
        np.matmul(rule.w, num, out=sub[s:e])
    sub *= top
    sub *= 4.0 * (e_ * e_ * e_ / a_)
    up = np.flatnonzero(w_ > split)  # Gauss in x above x_split where the caps reach beyond it (w > 0.02)
    if up.size:
        split_up = split.take(up)
        sub[up] += _gauss_x(split_up, w_.take(up) - split_up, a_.take(up), b_.take(up), half_.take(up), rule)
    return sub
