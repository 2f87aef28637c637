r"""Closed forms for the torsion, bending and shear stiffness of two equal bonded spheres (few fitted constants).

Normalised as the normal load's (:mod:`bondcontact.surrogate.closed_form`): :math:`E_p = R_p = 1`,
:math:`\lambda = R_b/R_p`, :math:`\beta = E_p/E_b`, :math:`g = L_c/R_p`; stiffness per unit *relative*
rotation (torsion, bending: over :math:`E_p R_p^3`) or translation (shear: over :math:`E_p R_p`) of the two
equatorial sections.  The same decomposition as the normal load: the planes through the bond's edge on each
sphere (height :math:`s_a = \sqrt{1-\lambda^2}` above its centre) cut the body into two *truncated spheres*
and a *core* (the cylinder :math:`r \le \lambda` between the planes, of length :math:`L_c = g + 2w`,
:math:`w = 1 - s_a`), in series:

.. math::  \frac1k = 2\,C_{sphere} + \frac1{K_{core}}.

**Core** as parallel columns, each the two caps (height :math:`s(r) - s_a`) and the bond (local
thickness :math:`t(r) = g + 2(1 - s(r))`) in series (:func:`core_integral`, exact in closed form):

- torsion: tubes in shear, :math:`K = \int_0^\lambda 2\pi r^3\,dr / (2(s-s_a)/G_p + t/G_b)`;
- bending: fibres in tension, :math:`K = \int_0^\lambda \pi r^3\,dr / (2(s-s_a)/E_p + t/(f_b E_b))`, the
  bond's modulus raised by its confinement :math:`f_b` (the normal load's thin-layer solution,
  :func:`~bondcontact.surrogate.closed_form.confinement`, at a fitted multiple of the lens's shape factor);
- shear: a Timoshenko beam, columns in shear (:math:`\int 2\pi r\,dr/(2(s-s_a)/(\kappa G_p) +
  t/(\kappa G_b))`, Cowper's :math:`\kappa = 6(1+\nu)/(7+6\nu)` of a circular section, times a fitted
  factor) in series with the flexure of the core held at both ends (:func:`flexure_compliance`).

**Truncated sphere**: the rigid circular punch on a half-space, of radius :math:`a = \lambda`, reduced as the
disc covers more of the section by :math:`\psi(\lambda) = h^{p_0}(1 + p_1\lambda h)` (:math:`\psi(0) = 1`,
:math:`\psi(1) = 0`), :math:`h` (:data:`PSI_VARIABLE`) the truncated sphere's height :math:`s_a = \sqrt{1-\lambda^2}`
for torsion and bending (as :math:`\lambda \to 1` it becomes a slab of that height, which vanishes as
:math:`\sqrt{2(1-\lambda)}`, not as :math:`1-\lambda`), :math:`1-\lambda` for shear:

- torsion (Reissner-Sagoci, bonded punch): :math:`T = \tfrac{16}{3} G a^3 \varphi`, :math:`C = 3\psi/(16 G_p a^3)`;
- rocking (frictionless punch): :math:`M = \tfrac43 E^* a^3\theta = 8 G a^3\theta/(3(1-\nu))`,
  :math:`C = 3(1-\nu_p)\psi/(8 G_p a^3)` (the normal load's :math:`F = 2E^*a\delta` with the same
  :math:`E^* = E/(1-\nu^2)`; half of it, :math:`4Ga^3/(3(1-\nu))`, left the closed form 2x too soft at a
  stiff thin neck, where the punch is all there is);
- sliding: :math:`F = 8 G a \delta/(2-\nu)`, :math:`C = (2-\nu_p)\psi/(8 G_p a)`, and, since the core held at
  both ends carries the moment :math:`Q L_c/2` into each punch, the punch's rocking compliance times that lever
  arm squared, :math:`(L_c/2)^2 C_{rock}` (the punch is not a clamp: at a stiff thin neck this is a quarter of
  the compliance).

**Rim** (:func:`rim`): a bond stiffer than the particles reaching the equator, a fitted term in parallel with
the core that vanishes at :math:`\beta \le 1` and against the neck as :math:`\lambda \to 0`.

**Limits, exact by construction** (tests/test_surrogate_lateral.py):

- :math:`\lambda \to 0` at fixed :math:`g`: :math:`\psi \to 1`, the core tends to the bond cylinder of length
  :math:`g`: the rigid-punch neck, punch springs in series with :math:`G_bJ/g`, :math:`E_bI/g` and the
  Timoshenko neck held at both ends :math:`1/(g/(\kappa G_b A) + g^3/(12 E_b I))` (with the punches' rocking
  under its end moments :math:`Qg/2`);
- :math:`\lambda = 1`, :math:`\beta = 1`, :math:`\nu_b = \nu_p`: :math:`C = 0`, :math:`f_b = 1`, columns of
  the constant length :math:`L = 2 + g`: :math:`k_t = GJ/L` and :math:`k_b = EI/L` exactly (the FE's own
  closed forms, tests/test_fourier.py), the shear Timoshenko's clamped beam (an approximation: the FE's
  sections do not warp; the fitted factor on :math:`\kappa` measures it);
- :math:`\beta \to \infty` (layer dominates): the lens of bond between rigid spheres, :math:`\int 2\pi r^3
  G_b/t\,dr` (torsion, exact in the thin-layer limit: simple shear), :math:`f_b\int \pi r^3 E_b/t\,dr`
  (bending), :math:`\kappa\int 2\pi r G_b/t\,dr` (shear, where the flexure is negligible).

**Coupling** (moment about a sphere's centre per relative translation): by the statics of the half body,
:math:`M = -z_c Q` exactly, so :math:`k_{sb} = -(1 + g/2)\,k_s` (over :math:`E_p R_p^2`;
:func:`bondcontact.fem.fourier.lateral_summary`).
"""

from __future__ import annotations

import json
import math
from functools import lru_cache
from pathlib import Path

import numpy as np

from .confinement import confinement, shaped
from .flexure import flexure_compliance, flexure_flat
from .terms import Terms, edge, power_from_log

__all__ = ["LOADS", "CONSTANTS_FILE", "constants", "reference_constants", "REFERENCE_RIM_POWER_FLOOR", "bounds",
           "PARAMETER_NAMES", "PSI_VARIABLE", "START", "LOWER", "UPPER",
           "psi_n", "core_integral", "punch_compliance", "kappa", "flexure_compliance", "rim", "evaluate",
           "evaluate_block", "coupling", "neck"]

LOADS = ("torsion", "bending", "shear")

#: the fitted constants (written by the rule atlas_fit on config/atlas-lateral.yaml's atlas, copied here)
CONSTANTS_FILE = Path(__file__).with_name("data") / "lateral_surrogates.json"

#: the fitted constants of each load, in the order of its parameter vector
_RIM = ("rim_gain", "rim_width", "rim_power")
PARAMETER_NAMES = {
    "torsion": ("psi_exponent", "psi_linear", *_RIM),
    "bending": ("psi_exponent", "psi_linear", "conf_shape", *_RIM),
    "shear": ("psi_exponent", "psi_linear", "kappa_factor", *_RIM),
}
#: the variable h of each load's psi = h**p0 (1 + p1 lam h): the truncated sphere's height s_a ("height") or
#: 1 - lambda ("one_minus_lambda").  Chosen by the fit objective on the fit set (mean |ln(k/k_FE)|^4)^(1/4), on the
#: default-grid lateral atlas: torsion 0.1016 -> 0.0826 and bending 0.0674 -> 0.0606 with s_a, shear 0.0812 ->
#: 0.0878 (worse), so shear keeps 1 - lambda; with 1 - lambda the torsion's exponent sat at its lower bound 0.05.
#: (The normal load's closed form keeps 1 - lambda: s_a raised its objective 0.0180 -> 0.0195.)
PSI_VARIABLE = {"torsion": "height", "bending": "height", "shear": "one_minus_lambda"}
#: starting values and bounds of the fit (exponents positive; kappa_factor near the Timoshenko 1)
START = {"torsion": [1.0, 0.0, 0.5, 0.05, 0.5], "bending": [1.0, 0.0, 0.4, 0.5, 0.05, 0.5],
         "shear": [1.0, 0.0, 1.0, 0.5, 0.05, 0.5]}
LOWER = {"torsion": [0.05, -2.0, 0.0, 1e-4, 0.05], "bending": [0.05, -2.0, 0.0, 0.0, 1e-4, 0.05],
         "shear": [0.05, -2.0, 0.5, 0.0, 1e-4, 0.05]}
UPPER = {"torsion": [5.0, 5.0, 100.0, 1.0, 2.0], "bending": [5.0, 5.0, 5.0, 100.0, 1.0, 2.0],
         "shear": [5.0, 5.0, 2.0, 100.0, 1.0, 2.0]}

#: The evaluator's reference need not be the closed form: a rim power below 1 cusps :func:`rim` at Ep = Eb,
#: and a spline cannot follow the residual of a cusp.  The rule atlas_fit refits a load whose closed form's
#: power falls below this with the power at least this (``evaluator_reference`` in :data:`CONSTANTS_FILE`):
#: evaluator max % (2026-12-18, docs/atlas.md) torsion 0.44 -> 0.17 on the 100 check points, 1.36 -> 0.34 on 30
#: FE points in Rb/Rp 0.98-1 drawn after the choice; bending 0.63 -> 0.63, 1.09 -> 0.58.  The closed forms keep
#: their powers: floored, their unseen maxima would rise from 18 to 25 %.
REFERENCE_RIM_POWER_FLOOR = 1.0
_RIM_POWER = {load: names.index("rim_power") for load, names in PARAMETER_NAMES.items()}


def bounds(load: str, rim_power_floor: float | None = None) -> tuple[list[float], list[float], list[float]]:
    """``(start, lower, upper)`` of ``load``'s fit (:data:`START`, :data:`LOWER`, :data:`UPPER`), the rim power's
    lower bound (and start, if below) raised to ``rim_power_floor`` if given."""
    start, lower, upper, i = list(START[load]), list(LOWER[load]), list(UPPER[load]), _RIM_POWER[load]
    if rim_power_floor is not None and not lower[i] <= rim_power_floor <= upper[i]:
        raise ValueError(f"rim_power_floor {rim_power_floor} outside the rim power's bounds [{lower[i]}, {upper[i]}]")
    if rim_power_floor is not None:
        lower[i], start[i] = rim_power_floor, max(start[i], rim_power_floor)
    return start, lower, upper


@lru_cache(maxsize=1)
def _record() -> dict:
    return json.loads(CONSTANTS_FILE.read_text())


def constants(load: str) -> list[float]:
    """The packaged fitted constants of ``load`` (:data:`CONSTANTS_FILE`), in :data:`PARAMETER_NAMES` order;
    ``KeyError``/``OSError`` if none are packaged."""
    rec = _record()["closed_form_lateral"][load]["constants"]
    return [rec[n] for n in PARAMETER_NAMES[load]]


def reference_constants(load: str) -> list[float]:
    """The packaged constants of the evaluator's reference for ``load``: its ``evaluator_reference`` record's
    (:data:`REFERENCE_RIM_POWER_FLOOR`) where there is one, else the closed form's (:func:`constants`)."""
    rec = _record().get("evaluator_reference", {}).get(load)
    return constants(load) if rec is None else [rec["constants"][n] for n in PARAMETER_NAMES[load]]


def psi_n(u, n_max: int = 3) -> list[np.ndarray]:
    r""":math:`\psi_n(u) = \int_0^1 t^n/(1+ut)\,dt` for n = 0..n_max (u > -1): the recurrence
    :math:`\psi_n = (1/n - \psi_{n-1})/u` from :math:`\psi_0 = \ln(1+u)/u` where :math:`|u| \ge 1/2`; below, where
    it cancels, the integral by the Gauss-Legendre rule :data:`_PSI_X`, :data:`_PSI_W` (a sum of positive terms)."""
    u = np.asarray(u, dtype=float)
    flat = np.ravel(u)
    out = [np.empty(flat.shape) for _ in range(n_max + 1)]
    below = np.abs(flat) < 0.5
    n_below = int(np.count_nonzero(below))
    parts = (("up", n_below < flat.size, ~below), ("below", n_below > 0, below))
    for part, any_, mask in parts:
        if not any_:
            continue
        at = None if n_below in (0, flat.size) else np.flatnonzero(mask)  # no gather, scatter for all in one part
        x = flat if at is None else flat.take(at)
        if part == "up":  # NaN too
            rec = [np.log(1.0 + x) / x]  # |u| >= 1/2: 1 + u exact below -1/2, ln(1 + u) >= 0.4 above; log1p 2.5x slower
            for n in range(1, n_max + 1):
                rec.append((1.0 / n - rec[-1]) / x)
        else:  # sum_i w_i x_i^n/(1 + u x_i), a sub-block of points at a time (the nodes' temporaries stay small)
            rec = np.empty((n_max + 1, x.size))
            weights = np.stack([_PSI_W * _PSI_X**n for n in range(n_max + 1)])
            buf = np.empty((_PSI_X.size, min(_PSI_SUB, x.size)))
            for s in range(0, x.size, _PSI_SUB):
                e = min(s + _PSI_SUB, x.size)
                r = buf[:, :e - s]
                np.multiply(_PSI_X[:, None], x[s:e], out=r)
                r += 1.0
                np.divide(1.0, r, out=r)  # np.reciprocal's quotients at twice its speed
                np.matmul(weights, r, out=rec[:, s:e])
        for n in range(n_max + 1):
            if at is None:
                out[n][...] = rec[n]
            else:
                out[n][at] = rec[n]
    return [o.reshape(u.shape) for o in out]


#: the 12-point Gauss-Legendre rule on [0, 1] of :func:`psi_n` below |u| = 1/2: the integrand's pole at t = -1/u
#: lies outside the Bernstein ellipse of [0, 1] of parameter 3 + 8^(1/2) = 5.8, so its error falls as 5.8^-24 < 1e-18;
#: measured against the series in extended precision on 2e4 u in (-1/2, 1/2): 4.9e-16 at most for n <= 3 (the
#: downward recurrence it replaced 2.3e-16, at ~3 times the cost)
_PSI_X, _PSI_W = np.polynomial.legendre.leggauss(12)
_PSI_X, _PSI_W = 0.5 * (_PSI_X + 1.0), 0.5 * _PSI_W
#: points per sub-block of that rule, whose (12, 4096) temporary is reused: on 1e5 points at once (the atlas's
#: references are not cut in blocks) one temporary of all of them cost 120-160 ns a point (fresh pages on every
#: call), the sub-blocks 33-37
_PSI_SUB = 4096


def core_integral(lam, gap, Mp, Mb, weight: int) -> np.ndarray:
    r""":math:`\int_0^\lambda r^{1+2m}\,dr / (2(s(r)-s_a)/M_p + t(r)/M_b)` for ``weight`` m = 0 or 1, in closed form.

    With :math:`s = s_a + w\tau`, :math:`\tau \in [0, 1]`: :math:`r\,dr = -s\,ds`, :math:`r^2 = 1 - s^2`, and the
    denominator is linear, :math:`D_a(1 + u\tau)`, :math:`D_a = (g+2w)/M_b`,
    :math:`D_1 = 2w/M_p + g/M_b`, :math:`u = D_1/D_a - 1`; the numerator :math:`(1-s^2)^m s` is a polynomial in
    :math:`\tau`, integrated against :math:`1/(1+u\tau)` by :func:`psi_n`.
    """
    lam, gap, Mp, Mb = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (lam, gap, Mp, Mb)))
    lam2, sa, w = edge(np.ravel(lam))
    return shaped(_core_integral(lam2, sa, w, np.ravel(gap), np.ravel(Mp), np.ravel(Mb), weight), lam.shape)


def _core_integral(lam2, sa, w, gap, Mp, Mb, weight: int, p=None) -> np.ndarray:
    """:func:`core_integral` on flat arrays; ``p``: :func:`psi_n` of these columns' u if known (u depends on
    M_b/M_p alone, :func:`_torsion_psi`)."""
    Da = gap + 2.0 * w
    Da /= Mb
    if p is None and weight in (0, 1):
        p = psi_n(_columns_u(w, gap, Da, Mp, Mb), 1 if weight == 0 else 3)
    if weight == 0:  # s = sa + w tau
        poly = sa * p[0]
        poly += w * p[1]
    elif weight == 1:  # s - s^3 with s = sa + w tau; s_a (1 - s_a^2) = s_a lam^2
        poly = sa * lam2 * p[0]
        poly += w * (1.0 - 3.0 * (sa * sa)) * p[1]
        poly -= 3.0 * sa * (w * w) * p[2]
        poly -= w * w * w * p[3]  # products, not np.power (~18 ns a point)
    else:
        raise ValueError(f"weight must be 0 or 1, got {weight!r}")
    w_Da = w / Da
    w_Da *= poly
    return w_Da


def _columns_u(w, gap, Da, Mp, Mb) -> np.ndarray:
    """u = D_1/D_a - 1 of :func:`core_integral` (D_a given)."""
    u = 2.0 * w / Mp
    u += gap / Mb
    u /= Da
    u -= 1.0
    return u


def _torsion_psi(t: Terms) -> list[np.ndarray]:
    """:func:`psi_n` (n <= 3) of the columns of moduli (G_p, G_b), the torsion's; the shear's, (kappa_p G_p,
    kappa_b G_b) times its factor, have the same M_b/M_p, and so the same u, where nu_b = nu_p.  Once per block."""
    if "psi_G" not in t.memo:
        Da = t.gap + 2.0 * t.w
        Da /= t.Gb
        t.memo["psi_G"] = psi_n(_columns_u(t.w, t.gap, Da, t.Gp, t.Gb))
    return t.memo["psi_G"]


def kappa(nu) -> np.ndarray:
    """Cowper's shear coefficient of a solid circular section, :math:`6(1+\\nu)/(7+6\\nu)`."""
    nu = np.asarray(nu, dtype=float)
    return 6.0 * (1.0 + nu) / (7.0 + 6.0 * nu)


def punch_compliance(load: str, a, nu) -> np.ndarray:
    """One half-space's compliance under a rigid circular punch of radius ``a`` (E = 1): the module docstring's."""
    a, nu = np.asarray(a, dtype=float), np.asarray(nu, dtype=float)
    if load not in LOADS:
        raise ValueError(f"load must be one of {LOADS}, got {load!r}")
    return _punch(load, a, a**3, nu, 1.0 / (2.0 * (1.0 + nu)))


def _punch(load, a, a3, nu, G):
    if load == "torsion":
        return 3.0 / (16.0 * G * a3)
    if load == "bending":
        return 3.0 * (1.0 - nu) / (8.0 * G * a3)
    return (2.0 - nu) / (8.0 * G * a)


def _cores(load, p, t: Terms):
    if load == "torsion":
        return 2.0 * np.pi * _core_integral(t.lam2, t.sa, t.w, t.gap, t.Gp, t.Gb, 1, _torsion_psi(t))
    if load == "bending":
        # a bond softer than the particles is confined, as the normal's
        fb = confinement(p[2] * t.shape_factor * t.soft, t.nub, t.m_nub)
        return np.pi * _core_integral(t.lam2, t.sa, t.w, t.gap, 1.0, fb / t.beta, 1)
    kp = kappa(t.nu)
    kb, psi = (kp, _torsion_psi(t)) if t.same_poisson else (kappa(t.nub), None)
    shear_cols = 2.0 * np.pi * _core_integral(t.lam2, t.sa, t.w, t.gap, p[2] * kp * t.Gp, p[2] * kb * t.Gb, 0, psi)
    return 1.0 / (1.0 / shear_cols + flexure_flat(t.lam, t.w, t.gap, 1.0 / t.beta))


def rim(load: str, p, lam, beta, nu) -> np.ndarray:
    r"""The rim: a bond stiffer than the particles reaching the equator takes load from the sphere's thin wedge
    next to the loaded section, which the columns (no load transfer between them) miss (the normal load's
    closed form has the same term): :math:`g_r G_p (1/\beta - 1)_+^{p_r} \lambda^6 e^{-\sqrt{(1-\lambda)/w_r}}`,
    in parallel with the core; the :math:`\lambda^6` makes it vanish against every neck (at least
    :math:`\propto \lambda^4`, a slender neck's flexure) as :math:`\lambda \to 0`; it is 0 at :math:`\beta \ge 1`."""
    shape = np.broadcast_shapes(*(np.shape(x) for x in (lam, beta, nu)))
    lam, beta, nu = (np.ravel(np.broadcast_to(np.asarray(x, dtype=float), shape)) for x in (lam, beta, nu))
    stiff = np.maximum(1.0 / beta - 1.0, 0.0)
    return shaped(_rim(p, _rim_factors(lam, stiff, 1.0 / (2.0 * (1.0 + nu)), np.flatnonzero(stiff != 0))), shape)


def _rim_factors(lam, stiff, Gp, k) -> tuple:
    """What the loads' rims share on the pairs ``k`` where the bond is stiffer (``stiff`` = (1/beta - 1)_+ > 0):
    ``(size, k, G_p lam^6, ln stiff, sqrt(1 - lam))``, for :func:`_rim`."""
    lam_k = lam.take(k)
    lam_k2 = lam_k * lam_k
    root = np.sqrt(np.maximum(1.0 - lam_k, 0.0))
    return lam.size, k, Gp.take(k) * (lam_k2 * lam_k2 * lam_k2), np.log(stiff.take(k)), root


def _rim(p, factors) -> np.ndarray:
    """:func:`rim` from :func:`_rim_factors`: gain G_p lam^6 exp(power ln stiff - sqrt((1 - lam)/width)) where the
    bond is stiffer, 0 elsewhere."""
    gain, width, power = p[-3], p[-2], p[-1]
    size, k, g_lam6, log_stiff, root = factors
    out = np.zeros(size)
    if k.size:
        e = log_stiff * power
        e -= root / math.sqrt(width)
        np.exp(e, out=e)
        e *= g_lam6
        e *= gain
        out[k] = e
    return out


def evaluate(load: str, params, lam, beta, gap, nu, nub=None) -> np.ndarray:
    """Normalised stiffness of ``load`` (torsion, bending: over Ep Rp^3; shear: over Ep Rp) with ``params``."""
    if load not in LOADS:
        raise ValueError(f"load must be one of {LOADS}, got {load!r}")
    t = Terms(lam, beta, gap, nu, nub)
    return t.shaped(evaluate_block(load, np.asarray(params, dtype=float), t))


def evaluate_block(load: str, p, t: Terms) -> np.ndarray:
    """:func:`evaluate` on a :class:`Terms` block (flat), the fitted constants ``p`` in :data:`PARAMETER_NAMES`
    order."""
    lam, nu = t.lam, t.nu
    h = t.sa if PSI_VARIABLE[load] == "height" else t.one_lam
    psi = power_from_log(t.log_sa if h is t.sa else t.log_one_lam, p[0]) if p[0] > 0 else h ** p[0]
    psi *= 1.0 + p[1] * lam * h
    spheres = 2.0 * _punch(load, lam, t.lam3, nu, t.Gp) * psi
    if load == "shear":  # the core's end moments Q L_c/2 rock the punches
        half = 0.5 * (t.gap + 2.0 * t.w)
        spheres = spheres + 2.0 * half**2 * _punch("bending", lam, t.lam3, nu, t.Gp) * psi
    core = _cores(load, p, t)
    if "rim" not in t.memo:  # the three loads' rims share their factors
        t.memo["rim"] = _rim_factors(lam, t.stiff, t.Gp, t.stiff_at)
    core += _rim(p, t.memo["rim"])
    return 1.0 / (spheres + 1.0 / core)


def coupling(ks, gap) -> np.ndarray:
    """The shear-bending coupling over Ep Rp^2 from the shear stiffness over Ep Rp: -(1 + g/2) ks (statics)."""
    return -(1.0 + 0.5 * np.asarray(gap, dtype=float)) * np.asarray(ks, dtype=float)


def neck(load: str, lam, beta, gap, nu, nub=None, kappa_factor: float = 1.0) -> np.ndarray:
    """The rigid-punch neck: the two punches of radius ``lam`` in series with the bond cylinder of length ``gap``
    (the λ -> 0 limit of :func:`evaluate`; for the tests)."""
    nub = nu if nub is None else nub
    lam, beta, gap, nu, nub = (np.asarray(x, dtype=float) for x in (lam, beta, gap, nu, nub))
    Eb, Gb = 1.0 / beta, 1.0 / (beta * 2.0 * (1.0 + nub))
    A, J, I = np.pi * lam**2, np.pi * lam**4 / 2.0, np.pi * lam**4 / 4.0
    if load == "torsion":
        bond = Gb * J / gap
    elif load == "bending":
        bond = Eb * I / gap
    else:
        bond = 1.0 / (gap / (kappa_factor * kappa(nub) * Gb * A) + gap**3 / (12.0 * Eb * I))
    punches = 2.0 * punch_compliance(load, lam, nu)
    if load == "shear":
        punches = punches + 2.0 * (0.5 * gap) ** 2 * punch_compliance("bending", lam, nu)
    return 1.0 / (punches + 1.0 / bond)
