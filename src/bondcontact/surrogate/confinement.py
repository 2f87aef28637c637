r"""The confinement of a bonded layer: the closed forms' elastic building blocks that know nothing of the bond's
geometry (split from :mod:`bondcontact.surrogate.closed_form`, which re-exports them).

:func:`confined_ratio` (uniaxial strain over Young's modulus), :func:`bonded_punch_ratio` (Mossakovskii's bonded
over the frictionless rigid punch), :func:`confinement` (a thin disc bonded between rigid plates, the classical
pressure solution) and its tabled fast path (:func:`rigid_plate_factor`, :func:`confined_fast`), and the loaded
radius of a half-space under a pressure gathered at the axis (:func:`loaded_radius_ratio`).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

__all__ = ["bonded_punch_ratio", "confined_fast", "confined_ratio", "confinement", "loaded_radius_ratio",
           "plate_factor", "rigid_plate_factor", "rigid_plate_factor_over", "shaped"]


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
    if x.size and float(x.min()) > 1e-9:  # every nu below 1/2 (a NaN fails): the same quotients, without np.where
        return (1.0 - nu) * np.log1p(2.0 * x) / x
    return np.where(x > 1e-9, (1.0 - nu) * np.log1p(2.0 * x) / np.where(x > 1e-9, x, 1.0), 2.0 * (1.0 - nu))


def confinement(S, nu, m=None) -> np.ndarray:
    r"""Compression modulus of a thin layer bonded between rigid plates over its Young's modulus.

    The classical pressure solution for a compressible disc of shape factor :math:`S = a/(2t)` (parabolic
    lateral displacement across the thickness): :math:`E_c/E = 1 + (M/E - 1)\,B(x)`,
    :math:`B(x) = 1 - 2 I_1(x)/(x I_0(x))`, :math:`x^2 = 48 (G/M) S^2`; for small :math:`S` it is
    :math:`1 + 2 S^2 (1 - E/M)\cdot 3G/E`, the incompressible :math:`1 + 2S^2` as :math:`\nu \to 1/2`,
    and :math:`M/E` (uniaxial strain) for a thin layer.  ``m``: :func:`confined_ratio` of ``nu`` if known.  The
    Bessel functions only where x > 1e-4 (a bond at least as stiff as the particles is not confined: S = 0, and
    the result is 1 exactly), by :func:`plate_factor`.
    """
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
        B[big] = plate_factor(x.take(big))
    B *= m - 1.0
    B += 1.0
    return shaped(B, shape)


def _series_coefficients(n: int) -> np.ndarray:
    """Horner's coefficients (highest degree first, one column per series) of :func:`plate_factor`'s two power
    series in q = x^2/4 to degree ``n``: I0's sum q^k/(k!)^2 and sum_k>=1 k q^(k-1)/(k! (k+1)!), each rounded once
    from its exact fraction (the latter's degree-n coefficient is 0)."""
    from fractions import Fraction
    from math import factorial

    i0 = [Fraction(1, factorial(k) ** 2) for k in range(n + 1)]
    rest = [Fraction(k + 1, factorial(k + 1) * factorial(k + 2)) for k in range(n)] + [Fraction(0)]
    return np.array([[float(a), float(b)] for a, b in zip(i0[::-1], rest[::-1])])[:, :, None]


#: where :func:`plate_factor` passes from its power series to scipy's scaled Bessel functions (Cephes' own split)
_SERIES_MAX = 8.0
#: the series to q^22: at q = 16 (x = 8) the first term left out is 1.7e-20 of I0's sum and 2.2e-20 of the other
_SERIES = _series_coefficients(22)


def plate_factor(x) -> np.ndarray:
    r""":func:`confinement`'s :math:`B(x) = 1 - 2 I_1(x)/(x I_0(x))` (x > 0, any shape).  Up to x = 8 as the quotient of
    two power series in :math:`q = x^2/4` with positive terms, :math:`B = q\sum_{k\ge1} k q^{k-1}/(k!(k+1)!) \big/
    \sum_k q^k/(k!)^2` (the difference of :math:`I_0`'s and :math:`2I_1/x`'s series, so it does not cancel as x -> 0),
    one Horner's scheme for both (scipy's i0e and i1e cost ~50 ns a point each here, the series ~12 together);
    above, by scipy's i0e and i1e.  Within 4e-16 of the Bessel functions' quotient (tests/test_surrogate.py)."""
    from scipy.special import i0e, i1e

    x = np.asarray(x, dtype=float)
    if x.ndim != 1:
        return plate_factor(np.ravel(x)).reshape(x.shape)
    low = x <= _SERIES_MAX
    n_low = int(np.count_nonzero(low))
    if n_low < x.size:
        out = np.empty(x.shape)
        at = np.flatnonzero(~low)
        xs = x.take(at)
        out[at] = 1.0 - 2.0 * i1e(xs) / (xs * i0e(xs))
        if not n_low:
            return out
        at = np.flatnonzero(low)
        out[at] = plate_factor(x.take(at))
        return out
    q = x * x
    q *= 0.25
    acc = np.empty((2, x.size))
    acc[...] = _SERIES[0]
    for c in _SERIES[1:]:
        acc *= q
        acc += c
    out = np.multiply(q, acc[1], out=q)
    out /= acc[0]
    return out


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
    return _at_position(pos, lB, dlB)


def _at_position(pos: np.ndarray, lB: np.ndarray, dlB: np.ndarray) -> np.ndarray:
    """B from the table at ``pos``, the position in ln x in table steps (overwritten: the result)."""
    i = pos.astype(np.intp)
    np.clip(i, 0, len(dlB) - 1, out=i)
    pos -= i
    pos *= dlB.take(i)  # take: ~2x faster than indexing with a 2-D index array
    pos += lB.take(i)
    return np.exp(pos, out=pos)


def rigid_plate_factor_over(inv_x) -> np.ndarray:
    """:func:`rigid_plate_factor` at :math:`x = 1/` ``inv_x`` (the same table, from ln of ``inv_x``: no reciprocal;
    overwrites nothing); :func:`~bondcontact.surrogate.lens.local_confinement`'s path."""
    l0, inv_h, lB, dlB = _rigid_plate_table()
    pos = np.log(inv_x)
    pos += l0
    pos *= -inv_h
    return _at_position(pos, lB, dlB)


def confined_fast(S, nu, m) -> np.ndarray:
    """:func:`confinement` with :math:`B` from :func:`rigid_plate_factor` (S > 0; ``m`` its :func:`confined_ratio`)."""
    f = rigid_plate_factor(np.sqrt(24.0 / ((1.0 + nu) * m)) * S)
    f *= m - 1.0
    f += 1.0
    return f


#: ln of :func:`loaded_radius_ratio` at X = 1e-3 ... 1e7, 8 points a decade equally spaced in ln X: the double integral
#: of its docstring by a 300- and a 301-point Gauss--Legendre rule in u = ln(1 + X rho^2) (staggered, so that no node
#: meets the kernel's logarithmic singularity), Richardson-extrapolated with the 150/151-point rule (the rule's error
#: is O(1/n): the uniform load's 3 pi^2/32 to 3e-6), over the same at X = 1e-6; linear interpolation of the table is
#: good to 4.4e-4 (tests/test_surrogate.py holds it to nested adaptive quadrature)
_LOADED_RADIUS_LN = (
    -0.000067, -0.000089, -0.000118, -0.000158, -0.000211, -0.000281, -0.000374, -0.000499, -0.000665, -0.000886,
    -0.001180, -0.001572, -0.002092, -0.002783, -0.003699, -0.004911, -0.006511, -0.008617, -0.011377, -0.014974,
    -0.019633, -0.025617, -0.033226, -0.042789, -0.054646, -0.069127, -0.086533, -0.107109, -0.131034, -0.158414,
    -0.189281, -0.223608, -0.261320, -0.302304, -0.346427, -0.393547, -0.443515, -0.496187, -0.551425, -0.609099,
    -0.669090, -0.731286, -0.795587, -0.861901, -0.930144, -1.000237, -1.072112, -1.145701, -1.220945, -1.297788,
    -1.376176, -1.456059, -1.537392, -1.620128, -1.704226, -1.789643, -1.876341, -1.964281, -2.053427, -2.143743,
    -2.235194, -2.327746, -2.421368, -2.516026, -2.611690, -2.708330, -2.805916, -2.904421, -3.003816, -3.104075,
    -3.205171, -3.307079, -3.409776, -3.513236, -3.617437, -3.722356, -3.827972, -3.934264, -4.041212, -4.148796,
    -4.256997,)
_LOADED_RADIUS_LNX = (float(np.log(1e-3)), float(np.log(1e7)))
#: the table as an array, and its differences
_LOADED_RADIUS_TABLE = (np.asarray(_LOADED_RADIUS_LN), np.diff(_LOADED_RADIUS_LN))


def loaded_radius_ratio(X) -> np.ndarray:
    r"""The radius of the rigid punch as compliant as a half-space under the pressure :math:`p \propto 1/(1 + X
    \rho^2)` on the disc :math:`\rho = r/\lambda \le 1`, over that of a uniform pressure on the disc (the
    pressure a lens of thickness :math:`g + r^2` carries between rigid spheres, :math:`X = \lambda^2/g`).

    The compliance is the load-weighted mean displacement, :math:`C = \iint p\,p'/|x - x'| \,dA\,dA' / (\pi E^*
    P^2)`; the radius is :math:`1/(2 E^* C)` (a rigid punch's), over :math:`32\lambda/(3\pi^2)`, a uniform load's.
    1 at :math:`X \to 0` (a flat layer loads the disc uniformly), :math:`1 - 0.067 X` for small X, 0.65 at X = 30
    and 0.29 at 1000: a load gathered near the axis loads the half-space like a much smaller punch (the second
    moment of the pressure, :math:`2 (\lambda^2/\ln(1 + X) - g)`, is ruled by its far tail: its radius is 1.47
    times this at X = 300).  By linear interpolation of ln of a table in ln X, linear in X below it (to the small-X
    slope) and continued at its last slope beyond 1e7.
    """
    X = np.asarray(X, dtype=float)
    shape, X = X.shape, np.ravel(X)
    lo, hi = _LOADED_RADIUS_LNX
    table, diff = _LOADED_RADIUS_TABLE
    # the interval by its index on the equally spaced ln X (np.interp's search cost ~40 ns a point), the last one
    # continued beyond ln X = hi at its slope; below lo the small-X line
    pos = np.log(np.maximum(X, 1e-300))
    pos -= lo
    pos *= (table.size - 1) / (hi - lo)
    with np.errstate(invalid="ignore"):  # NaN, inf: clipped, and NaN or the line's limit again below
        i = pos.astype(np.intp)
    np.clip(i, 0, table.size - 2, out=i)
    pos -= i
    pos *= diff.take(i)
    pos += table.take(i)
    small = np.flatnonzero(X < 1e-3)
    if small.size:
        pos[small] = table[0] * X[small] / 1e-3
    return shaped(np.exp(pos, out=pos), shape)
