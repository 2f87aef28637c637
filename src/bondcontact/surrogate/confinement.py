r"""The confinement of a bonded layer: the closed forms' elastic building blocks that know nothing of the bond's
geometry (split from :mod:`bondcontact.surrogate.closed_form`, which re-exports them).

:func:`confined_ratio` (uniaxial strain over Young's modulus), :func:`bonded_punch_ratio` (Mossakovskii's bonded
over the frictionless rigid punch), :func:`confinement` (a thin disc bonded between rigid plates, the classical
pressure solution) and its tabled fast path (:func:`rigid_plate_factor`, :func:`confined_fast`).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

__all__ = ["bonded_punch_ratio", "confined_fast", "confined_ratio", "confinement", "rigid_plate_factor", "shaped"]


def shaped(value: np.ndarray, shape: tuple):
    """A flat result in ``shape``; a numpy scalar for scalar inputs (as the arithmetic on them gives)."""
    return value.reshape(shape) if shape else value[0]


def confined_ratio(nu) -> np.ndarray:
    """Uniaxial-strain (confined) over Young's modulus, :math:`M/E = (1-\\nu)/((1+\\nu)(1-2\\nu))`."""
    nu = np.asarray(nu, dtype=float)
    return (1.0 - nu) / ((1.0 + nu) * (1.0 - 2.0 * nu))


def bonded_punch_ratio(nu) -> np.ndarray:
    """Stiffness of a bonded over a frictionless rigid circular punch on a half-space.

    Mossakovskii (1954): bonded :math:`P = 4 G a \\delta \\ln(3-4\\nu)/(1-2\\nu)`, frictionless
    :math:`P = 4 G a \\delta/(1-\\nu)`; the ratio is :math:`(1-\\nu)\\ln(3-4\\nu)/(1-2\\nu)` (1.10 at
    :math:`\\nu = 0`, 1.04 at 0.25, 1 at 0.5).
    """
    nu = np.asarray(nu, dtype=float)
    x = 1.0 - 2.0 * nu
    return np.where(x > 1e-9, (1.0 - nu) * np.log1p(2.0 * x) / np.where(x > 1e-9, x, 1.0), 2.0 * (1.0 - nu))


def confinement(S, nu, m=None) -> np.ndarray:
    r"""Compression modulus of a thin layer bonded between rigid plates over its Young's modulus.

    The classical pressure solution for a compressible disc of shape factor :math:`S = a/(2t)` (parabolic
    lateral displacement across the thickness): :math:`E_c/E = 1 + (M/E - 1)\,B(x)`,
    :math:`B(x) = 1 - 2 I_1(x)/(x I_0(x))`, :math:`x^2 = 48 (G/M) S^2`; for small :math:`S` it is
    :math:`1 + 2 S^2 (1 - E/M)\cdot 3G/E`, the incompressible :math:`1 + 2S^2` as :math:`\nu \to 1/2`,
    and :math:`M/E` (uniaxial strain) for a thin layer.  ``m``: :func:`confined_ratio` of ``nu`` if known.  The
    Bessel functions only where x > 1e-4 (a bond at least as stiff as the particles is not confined: S = 0, and
    the result is 1 exactly).
    """
    from scipy.special import i0e, i1e

    m = confined_ratio(nu) if m is None else m
    S, nu, m = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (S, nu, m)))
    shape = S.shape
    S, nu, m = np.ravel(S), np.ravel(nu), np.ravel(m)
    G_over_M = 1.0 / (2.0 * (1.0 + nu) * m)
    x = np.sqrt(48.0 * G_over_M) * S
    B = x * x
    B /= 8.0
    big = np.flatnonzero(x > 1e-4)
    if big.size:
        xs = x[big]
        B[big] = 1.0 - 2.0 * i1e(xs) / (xs * i0e(xs))
    B *= m - 1.0
    B += 1.0
    return shaped(B, shape)


@lru_cache(maxsize=1)
def _rigid_plate_table() -> tuple[float, float, np.ndarray, np.ndarray]:
    r"""(ln x_0, 1/h, ln B, its differences) of :func:`confinement`'s :math:`B(x) = 1 - 2 I_1(x)/(x I_0(x))` on
    6001 points equally spaced in ln x over :math:`10^{-3} \le x \le 10^6`."""
    from scipy.special import i0e, i1e

    lx = np.linspace(np.log(1e-3), np.log(1e6), 6001)
    x = np.exp(lx)
    lB = np.log(1.0 - 2.0 * i1e(x) / (x * i0e(x)))
    return float(lx[0]), float(1.0 / (lx[1] - lx[0])), lB, np.diff(lB)


def rigid_plate_factor(x) -> np.ndarray:
    r""":math:`B(x)` of :func:`confinement` by linear interpolation of ln B in ln x on a table
    (:func:`_rigid_plate_table`), extrapolated linearly beyond it (to the series :math:`x^2/8` below x = 1e-3,
    where ln B is linear in ln x; by less than 1e-5 above 1 beyond 1e6, where B is within 2e-6 of 1): good to
    3e-6 relative for 1e-6 <= x <= 1e7 (tests/test_surrogate.py); the fast path of :func:`local_confinement`."""
    l0, inv_h, lB, dlB = _rigid_plate_table()
    pos = np.log(x)
    pos -= l0
    pos *= inv_h
    i = pos.astype(np.intp)
    np.clip(i, 0, len(dlB) - 1, out=i)
    pos -= i
    pos *= dlB.take(i)  # take: ~2x faster than indexing with a 2-D index array
    pos += lB.take(i)
    return np.exp(pos, out=pos)


def confined_fast(S, nu, m) -> np.ndarray:
    """:func:`confinement` with :math:`B` from :func:`rigid_plate_factor` (S > 0; ``m`` its :func:`confined_ratio`)."""
    f = rigid_plate_factor(np.sqrt(24.0 / ((1.0 + nu) * m)) * S)
    f *= m - 1.0
    f += 1.0
    return f
