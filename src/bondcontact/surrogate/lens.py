r"""The lens's local confinement, :func:`local_confinement` (split from :mod:`bondcontact.surrogate.closed_form`,
which re-exports it): each column of the lens of bond confined as a layer bonded between rigid plates at its own
shape factor, and what that does to the core's columns.
"""

from __future__ import annotations

import numpy as np

from .confinement import rigid_plate_factor_over
from .terms import Terms

__all__ = ["GAUSS_POINTS", "local_confinement"]

#: the Gauss--Legendre rule of the lens's local confinement, on [-1, 1]: 6 points, the ratio R within 6.8e-4 of a
#: 400-point rule on 1e5 random soft pairs of the domain (its worst a thin lens reaching the equator, where s(r) has
#: a square-root end point), ~1e-6 on a disc; 8 points gave 1.1e-4, 12 3.3e-5, at about 1.3 and 1.7 times the cost
#: (tests/test_surrogate.py holds it to adaptive quadrature).  A 4-point rule for bonds at least as stiff as the
#: particles (their shape factor capped by the spheres' compliance) moved kn by 5.2e-4 at most on 2e5 random pairs,
#: but the fit on a subset of the atlas (tests/test_closed_form_fit.py) then stopped at its evaluation limit and a
#: refit on data moved by 1e-9 moved the constants by a factor 6, for a few % of the normal form's time: not taken
GAUSS_POINTS = 6
_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(GAUSS_POINTS)


def local_confinement(shape, gradient, spheres, t: Terms, eta, contrast=None,
                      mean: bool = True) -> tuple[np.ndarray, np.ndarray | None]:
    r"""The lens's local confinement on a :class:`Terms` block (flat): ``(R, f_mean)``.

    :math:`R = \int 2\pi r\,dr/(2\eta(s - s_a) + \beta t/f(r)) \big/ \int 2\pi r\,dr/(2\eta(s - s_a) + \beta t)`
    and the load-weighted mean of :math:`f`, where :math:`f(r)` is :func:`confinement` at the column's shape
    factor ``shape`` :math:`\cdot\,\ell/(2t)` times ``contrast`` (default :math:`1 - 1/\beta`, ``Terms.soft``;
    :func:`kn_block` passes ``Terms.bond_contrast``, the lateral strain's mismatch at the sphere's face), reduced by
    the spheres' compliance as :math:`S/(1 + \text{spheres}\cdot S M_b/(E_p\beta))`, with :math:`1/\ell = 1/\lambda +
    \text{gradient}\cdot t'/t`, :math:`t'` at :math:`\sqrt{r^2 + r_0^2}`, :math:`1/r_0^2 = 1/g + 1/\lambda^2`
    (module docstring).  Both integrals by one :data:`GAUSS_POINTS`-point Gauss--Legendre rule in :math:`u = \ln(1 +
    r^2/g)`, :math:`B` from :func:`rigid_plate_factor`; 1 and 1 exactly where the contrast is 0 (no
    confinement).  ``mean=False``: ``f_mean`` is None (not computed: :func:`kn_block` needs R alone).
    """
    R = np.ones_like(t.lam)
    f_mean = np.ones_like(t.lam) if mean else None
    contrast = t.soft if contrast is None else contrast
    k = np.flatnonzero(contrast != 0)  # on a float array np.flatnonzero costs ~15 ns a point here, on a mask ~1.4
    if not k.size:
        return R, f_mean
    R[k], fm = _confined(shape, gradient, spheres, t, eta, contrast, k, _GAUSS_X, _GAUSS_W, mean=mean)
    if mean:
        f_mean[k] = fm
    return R, f_mean


def _confined(shape, gradient, spheres, t: Terms, eta, contrast, k, x, weights, mean=True, mirrored=True):
    """(R, f_mean or None) of :func:`local_confinement` at the pairs ``k`` by the rule ``x``, ``weights`` (``x``
    symmetric about 0, as Gauss--Legendre's; ``mirrored=False``: every node by its own exp)."""
    # the nodes along the rows, the pairs along the columns: a pair's terms broadcast along contiguous rows
    lam, beta, gap, m, sa, lam2, c, nub = (a.take(k) for a in (t.lam, t.beta, t.gap, t.m_nub, t.sa, t.lam2, contrast,
                                                                t.nub))
    eta2 = 2.0 * np.broadcast_to(eta, t.lam.shape).take(k)
    # the rigid-plate factor's argument is x = sqrt(24/((1 + nu_b) M_b)) S (confinement): 1/x, the per-pair factors
    # scaled by its reciprocal before they meet the nodes
    scale = (1.0 + nub) * m
    scale /= 24.0
    np.sqrt(scale, out=scale)
    inv_shape = 2.0 / (shape * c)
    inv_shape *= scale
    X = lam2 / gap
    u = 0.5 * (x + 1.0)
    half = x.size // 2
    if mirrored and x.size % 2 == 0:
        # the nodes u on [0, 1] are symmetric about 1/2 (u_j + u_(n-1-j) = 1): the last half's (1 + X)^u are (1 + X)
        # over the first half's, mirrored, a division instead of an exp (~5.5 ns a point here)
        e = np.empty((x.size, k.size))
        np.multiply.outer(u[:half], np.log1p(X), out=e[:half])
        np.exp(e[:half], out=e[:half])
        X += 1.0
        np.divide(X, e[half - 1::-1], out=e[half:])
    else:
        e = np.multiply.outer(u, np.log1p(X))
        np.exp(e, out=e)                           # 1 + r^2/g at the nodes
    r2 = e - 1.0
    r2 *= gap
    s = 1.0 - r2
    np.sqrt(s, out=s)
    th = 1.0 + s
    np.divide(r2, th, out=th)
    th *= 2.0
    th += gap                                      # t(r) = g + 2 r^2/(1 + s)
    # 1/S = 2 (t/lam + gradient t')/(shape contrast) + spheres M_b/beta, t' = 2 r/s with r floored at r0: the lens's
    # thin centre, where t < 2 g, r < sqrt(g), is held by the columns around it, so that the axis's column is confined
    # over that zone, not over the whole bond (1/r0^2 = 1/g + 1/lam^2: sqrt(g), or lam for a flat layer, whose
    # confinement is the classical one)
    r0 = lam2 * gap
    r0 /= lam2 + gap
    inv_x = np.sqrt(r2 + r0)
    inv_x /= s
    inv_x *= (2.0 * gradient) * inv_shape
    inv_x += th * (inv_shape / lam)
    inv_x += (spheres * m / beta) * scale
    f = rigid_plate_factor_over(inv_x)
    f *= m - 1.0
    f += 1.0                                       # confinement's 1 + (M/E - 1) B
    caps = s - sa
    caps *= eta2
    bt = beta * th
    free = caps + bt
    np.divide(e, free, out=free)
    bt /= f
    bt += caps
    held = np.divide(e, bt, out=bt)
    hw = _weighted_rows(weights, held)
    R = hw / _weighted_rows(weights, free)
    if not mean:
        return R, None
    held *= f
    return R, _weighted_rows(weights, held) / hw


def _weighted_rows(weights, rows: np.ndarray) -> np.ndarray:
    """``weights @ rows`` row by row: a BLAS gemv over all the pairs at once starts OpenBLAS's threads, which on
    1e5 pairs here cost 1.35 CPU-s per wall second for no gain in wall time (bench_stiffness.py, the atlas's CPU
    rate x0.73 with them)."""
    out = weights[0] * rows[0]
    for w, row in zip(weights[1:], rows[1:]):
        out += w * row
    return out
