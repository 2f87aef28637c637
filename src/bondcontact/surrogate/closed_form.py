r"""A closed form for the normal stiffness of two equal bonded spheres, with few constants fitted on the atlas.

Normalised by the particle's modulus and radius (:math:`E_p = R_p = 1`): :math:`\lambda = R_b/R_p`,
:math:`\beta = E_p/E_b`, :math:`g = L_c/R_p`, :math:`\nu_p`, :math:`\nu_b`, and :math:`k = K_n/(E_p R_p)`.

**Decomposition.**  The plane through the bond's edge on each sphere (at height :math:`s_a =
\sqrt{1-\lambda^2}` above the sphere's centre) cuts the body into two *truncated spheres* (below the planes,
loaded through a disc of radius :math:`\lambda` and held at their equators) and a *core* (the cylinder
:math:`r \le \lambda` between the planes: the two spherical caps and the lens-shaped bond).  In series:

.. math::  \frac1k = 2\,C_s + \frac1{K_c}.

**Core** as parallel columns, each the two caps (height :math:`s(r) - s_a`, :math:`s(r) = \sqrt{1-r^2}`)
and the bond (local thickness :math:`t(r) = g + 2(1 - s(r))`) in series, the bond's modulus raised by
its confinement :math:`f(r) \ge 1`:

.. math::  K_c = \int_0^\lambda \frac{2\pi r\,dr}{2(s(r) - s_a) + \beta t(r)/f(r)},

for a constant :math:`f`

.. math::  K_c = \frac{2\pi w}{D_a}\Bigl[w\,\phi_1(u) + s_a\,\phi_2(u)\Bigr],

with :math:`w = 1 - s_a`, :math:`A = 2(1 - \beta/f)`, :math:`D_a = (\beta/f)(g + 2w)`, :math:`u = A w/D_a`,
:math:`\phi_2(u) = \ln(1+u)/u`, :math:`\phi_1(u) = (1 - \phi_2(u))/u` (:func:`core_columns`).  The
confinement of a lens is local: each column's bond is the rigid-plate layer (:func:`confinement`) at its
own shape factor :math:`S(r) = \ell(r)/(2 t(r))`, whose lateral length :math:`\ell` is the bond's radius
for a flat layer and the distance over which the lens thickens, :math:`t/t'`, where it thickens fast:
:math:`1/\ell = 1/\lambda + c\,t'(r)/t(r)`, the slope :math:`t' = 2r/s` taken at :math:`\sqrt{r^2 + r_0^2}` with
:math:`1/r_0^2 = 1/g + 1/\lambda^2`: the lens's thin centre (:math:`t < 2g` within :math:`r < \sqrt g`) is held by
the columns around it, so that the axis's column is confined over that zone, not over the whole bond (a flat layer,
:math:`\lambda^2 \ll g`, keeps the classical length :math:`\lambda`; without the floor the FE of thick lenses at
:math:`\lambda \to 1`, :math:`E_p/E_b` 31.6--100, :math:`g = 0.3` were 3--4.5 % less stiff than the form).  Measured
against FE with spheres 10^4 times stiffer than the
bond (63 cases, :math:`\lambda` 0.02--1, :math:`g` 0.001--0.3, :math:`\nu_b` 0.1--0.4, rtol 1e-3; computed for
this form, not part of the atlas), one shape factor of the lens's mean thickness (the form before) left a thin
lens under a wide bond 26 % short of its confinement (1.36 against 1.79 at :math:`\lambda = 1`, :math:`g =
0.001`, :math:`\nu_b = 0.4`, with its fitted shape constant 0.97); the local one, with the fitted constants, is
9.5 % short there, its worst, and 0.8 % off in the median (before the floor).  :math:`K_c` is then the
constant-:math:`f` closed form with :math:`f = 1` times the ratio of the integrals with :math:`f(r)` and with 1,
both by one 6-point Gauss--Legendre rule in :math:`\ln(1 + r^2/g)` (in which the free columns' weight :math:`r/t` is
nearly uniform; :func:`local_confinement`).

**Truncated sphere**: the rigid-punch compliance of a half-space, reduced as the disc covers more of the
section (:math:`\psi(1) = 0`),

.. math::  C_s = \frac{1-\nu_p^2 (1-\lambda^2)^{q_u u}}{2 a}\,\frac{\psi(\lambda)\,\Phi(\beta)}{f_s},
   \qquad \psi = (1-\lambda)^{e + e_u u + e_s (1 - 1/\beta)_+}\,(1 + c\,\lambda(1-\lambda)),

with :math:`a = \lambda` under a stiff bond and under a soft one the radius of the rigid punch as compliant as a
half-space under the lens's pressure :math:`\propto 1/(g + r^2)` (:func:`loaded_radius_ratio`, no fitted constant).
The :math:`(1-\lambda^2)^{q_u u}` lets the half-space's :math:`1-\nu_p^2` fade to the 1 of a cylinder in uniaxial
stress (the FE at :math:`E_p = E_b`, :math:`\lambda = 0.92` change by 0.3 % from :math:`\nu` 0.1 to 0.4, the
half-space's factor by 18 %).  How soon it fades depends on how the disc loads the truncated sphere: a rigid punch
gathers the pressure at its edge, a soft lens at the axis, a bond like the spheres spreads it over the disc and
the truncated sphere is the sooner a cylinder.  :math:`u = 1/\cosh(\ln\beta / w)` (1 at :math:`E_p = E_b`, 0 towards
either) weighs the fade's and :math:`\psi`'s extra exponents (the FE at :math:`E_p = E_b` need :math:`q` 1.2--1.8
over :math:`\lambda` 0.35--0.98, the rigid and soft sides about 0: a single :math:`q` was fitted to 0.40, which left
+3 to +5 % at :math:`\lambda` 0.57--0.92, :math:`E_p = E_b`, the largest broad bias of the residual; a constant
part beside :math:`q_u u` was fitted to 1.6e-41 and dropped).
Under a stiff bond :math:`\Phi` tends to Mossakovskii's bonded rigid punch,
:math:`1/` :func:`bonded_punch_ratio`, with no fitted factor (the FE necks at :math:`\lambda = 0.02`,
:math:`E_p/E_b = 0.01` sit within 1.3 % of it, at 0.1 within 1.2 % but for the thinnest gap, 3.6 %), its gain
weighted by the disc's membrane stiffness against the face's, :math:`\rho/(1+\rho)`, :math:`\rho \propto (g +
w)/(\beta\lambda)` (a thin disc holds the face's contraction less than a rigid one), and the
truncated sphere, a layer of height about :math:`s_a` bonded to the disc on one face and free to slide on the
equator, is confined as one: :math:`f_s` is
:func:`confinement` at :math:`S = \lambda/(4 s_a)` (its thin-layer limit as :math:`\lambda \to 1`) times the
spheres' contrast to a fitted power, :math:`(1 - \nu_b\beta/\nu_p)_+^n`, 1 where the bond is not stiffer.  (With a
rigid bond at :math:`\lambda = 0.92` the FE's stiffness grows by 27 % from :math:`\nu_p` 0.1 to 0.4; the form without
:math:`f_s` gave 11 %.  Linear in the contrast (:math:`n = 1`) it confined the sphere under :math:`E_p/E_b = 0.316`
too much: 6 % too stiff at :math:`\lambda = 0.98`, :math:`\nu = 0.4`; the fit puts :math:`n` near 5, a disc
restrains the sphere only once it is much the stiffer.)

A bond of another Poisson ratio than the spheres' drags the face outwards (:math:`\nu_b > \nu_p`) or less:
:math:`C_s` is divided by :attr:`Terms.face_drag` (no constant; 1 for :math:`\nu_b = \nu_p` and as
:math:`\beta \to 0`).

**Contrasts.**  A bond confined by the spheres, or a sphere by a stiff bond, is held by the difference of their
lateral strains under the same stress.  The lens's contrast is its own lateral strain, :math:`\nu_b\beta`, less
that of the sphere's face it is bonded to, over its own (:attr:`Terms.bond_contrast`): a half-space under a disc
stretches its surface there by :math:`(1-2\nu_p)(1+\nu_p)/2` (uniform pressure; outwards under tension, where the
bond contracts), a cylinder in uniaxial stress contracts it by :math:`\nu_p`, weighted by :math:`s_a^2` and
:math:`\lambda^2`: :math:`(1 - \nu_p/(\nu_b\beta))_+` at :math:`\lambda = 1` (the form before, everywhere), but a
neck is confined at :math:`E_p = E_b` and under a stiffer bond too.  That a much stiffer bond is not is the spheres'
compliance (:func:`local_confinement`'s ``spheres``: fitted to 2e-25, a dead term, with the cylinder's contrast alone;
0.91 now).  With the cylinder's contrast the FE's necks at :math:`\lambda = 0.02`, :math:`E_p = E_b`, :math:`g =
0.0173` were 4.8 % stiffer than the form at :math:`\nu_p = 0.25`, :math:`\nu_b = 0.4` and 3.4 % at :math:`\nu = 0.4`,
and 2.0 % less stiff at 0.1 (the constants before).  The truncated sphere's contrast is :math:`(1 - \nu_b\beta/\nu_p)_+`
(:attr:`Terms.sphere_contrast`, :math:`1 - \beta` for :math:`\nu_b = \nu_p`).

**Limits, exact by construction** (tests/test_surrogate.py):

- :math:`\lambda \to 0` at fixed :math:`g`: :math:`\psi \to 1`, :math:`f \to 1`, the core tends to the
  column :math:`\beta g/(\pi\lambda^2)`: the rigid-punch neck, analytical.neck_stiffness with
  punch_factor 1/2 (times :math:`\Phi`, which is 1 where the bond is as stiff as the particle);
- :math:`\lambda = 1`, :math:`\beta = 1`, :math:`\nu_b = \nu_p`: :math:`C_s = 0`, :math:`f = 1` and the
  columns have the constant height :math:`2 + g`: the homogeneous cylinder :math:`\pi/(2+g)` exactly;
- :math:`\beta \to \infty` (layer dominates): :math:`k \to (1/\beta) \int 2\pi r f(r)\,dr/t(r)`, the lens
  of bond between rigid spheres, free (:math:`f = 1`) for a thick layer, confined towards the uniaxial-strain
  modulus :math:`M_b/E_b = (1-\nu_b)/((1+\nu_b)(1-2\nu_b))` for a thin one;
- :math:`\lambda \to 0` at fixed :math:`g`, :math:`\beta \to 0`: Mossakovskii's bonded rigid punch on each
  half-space in series with the bond column (:math:`u`, :math:`f_s` and the rim act only at finite :math:`\lambda`).

The fitted terms (:data:`PARAMETER_NAMES`, 21 constants) are :math:`\psi` (with its uniform-load and soft-bond
exponents), :math:`\Phi` (with the disc's membrane rigidity), the Poisson fade under a uniform load (with
:math:`u`'s width; its constant part, fitted to 1.6e-41, was dropped), the confinement's shape, gradient and
spheres' compliance factors, the truncated sphere's confinement power, the blend of the loaded radius between a
stiff and a soft bond with the caps' spreading (a cone, ``cap_spread``) and the rim of a stiff bond reaching the
equator, its reach growing with the sphere's :math:`M/G` (:func:`kn_block`, commented term by term);
their constants come from the rule ``atlas_fit`` (:func:`fit`) and live in ``data/kn_surrogates.json`` with the fit's
provenance and its errors on atlas points it never saw.  :func:`skeleton` is the same decomposition
with no fitted constant (:math:`\psi = 1 - \lambda`, :math:`\Phi = f = 1`), the atlas evaluator's reference
where no constants are packaged (else :func:`reference_constants`: the form refitted with a rim no narrower than
:data:`REFERENCE_RIM_WIDTH_FLOOR`).
"""

from __future__ import annotations

import json
from functools import lru_cache
from pathlib import Path

import numpy as np

from .confinement import (
    bonded_punch_ratio,
    confined_fast,
    confined_ratio,
    confinement,
    loaded_radius_ratio,
    rigid_plate_factor,
    shaped,
)
from .lens import local_confinement
from .terms import Terms, edge, power_from_log, shape_factor

__all__ = ["Terms", "edge", "shaped", "kn_block", "core_columns", "lens_columns", "shape_factor", "confinement",
           "rigid_plate_factor", "loaded_radius_ratio", "confined_fast", "local_confinement", "skeleton", "kn",
           "confined_ratio", "bonded_punch_ratio", "CONSTANTS_FILE", "constants", "reference_constants",
           "PARAMETER_NAMES", "REFERENCE_RIM_WIDTH_FLOOR", "FIT_TOLERANCES", "fit", "relative_errors", "error_summary"]

#: the fitted constants (written by the rule atlas_fit, copied here with its provenance)
CONSTANTS_FILE = Path(__file__).with_name("data") / "kn_surrogates.json"

#: names of the fitted constants, in the order of the parameter vector
PARAMETER_NAMES = ("psi_exponent", "psi_linear", "stiff_power", "phi_soft", "phi_width", "conf_spheres",
                   "rim_gain", "rim_width", "rim_power", "spread", "cap_spread", "rim_poisson",
                   "conf_shape", "conf_gradient", "rim_reach_poisson", "uniform_width", "uniform_fade",
                   "uniform_psi_exponent", "psi_exponent_soft", "sphere_conf_power", "plate_rigidity")


def _phi12(u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(phi_1, phi_2) of :func:`core_columns`, by series where |u| is small (cancellation)."""
    u = np.asarray(u, dtype=float)
    small = np.flatnonzero(np.abs(u) < 1e-4)  # few: indices, not a mask (np.where and masks cost ~10x more)
    us = u
    if small.size:
        us = u.copy()
        us[small] = 1.0
    phi2 = np.log1p(us)
    phi2 /= us
    phi1 = 1.0 - phi2
    phi1 /= us
    if small.size:
        s = u[small]
        phi2[small] = 1.0 - s / 2 + s**2 / 3
        phi1[small] = 0.5 - s / 3 + s**2 / 4
    return phi1, phi2


def core_columns(lam, gap, beta_eff, eta=1.0) -> np.ndarray:
    """Normalised stiffness of the core's columns (caps and lens of bond in series), :math:`K_c`.

    ``beta_eff`` is :math:`E_p` over the bond's effective modulus.  Closed form of the integral in the
    module docstring; ``lam`` may be 1 (the caps are then hemispheres).
    """
    lam, gap, b, eta = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (lam, gap, beta_eff, eta)))
    _, sa, w = edge(np.ravel(lam))
    return shaped(_core_columns(sa, w, np.ravel(gap), np.ravel(b), np.ravel(eta)), lam.shape)


def _core_columns(sa, w, gap, b, eta):
    Da = gap + 2.0 * w
    Da *= b
    u = eta - b
    u *= 2.0
    u *= w
    u /= Da
    phi1, phi2 = _phi12(u)
    phi1 *= w
    phi2 *= sa
    phi1 += phi2
    scale = w / Da
    scale *= 2.0 * np.pi
    phi1 *= scale
    return phi1


def lens_columns(lam, gap) -> np.ndarray:
    r"""The lens of bond alone as free columns between rigid spheres, :math:`\int_0^\lambda 2\pi r\,dr/t(r)`
    :math:`= \pi\,[(1 + g/2)\ln(1 + 2w/g) - w]` (per unit bond modulus)."""
    lam, gap = np.asarray(lam, dtype=float), np.asarray(gap, dtype=float)
    sa = np.sqrt(np.maximum(1.0 - lam**2, 0.0))
    w = lam**2 / (1.0 + sa)
    return np.pi * ((1.0 + 0.5 * gap) * np.log1p(2.0 * w / gap) - w)


def _evaluate(p, lam, beta, gap, nu, nub):
    t = Terms(lam, beta, gap, nu, nub)
    return t.shaped(kn_block(p, t))


def kn_block(p, t: Terms) -> np.ndarray:
    """The normal closed form on a :class:`Terms` block (flat), the fitted constants ``p`` in
    :data:`PARAMETER_NAMES` order."""
    lam, beta, gap, nu, one_lam = t.lam, t.beta, t.gap, t.nu, t.one_lam
    # u: how uniformly the disc loads the truncated sphere, 1 where bond and spheres are alike (Ep = Eb), -> 0 towards
    # a rigid punch (stiff bond: the pressure gathers at the disc's edge) and a soft lens (at the axis).  Under a
    # uniform load the truncated sphere tends to the cylinder's uniaxial stress sooner: its psi and its Poisson fade
    # change with u (FE at Ep = Eb, Rb/Rp 0.7: kn changes 3.5 % from nu 0.1 to 0.4, a (1 - lam^2)^0.4 fade gave 8 %)
    log_beta = np.log(beta)  # also Phi's soft side's and the rim's
    # 1/cosh(y) = 2 e^-|y|/(1 + e^-2|y|): one exp (np.cosh and its reciprocal cost ~8 ns a point here, exp ~5.5)
    u = np.abs(log_beta)
    u /= -p[15]  # -|y|, y = ln(beta)/p15 as before
    np.exp(u, out=u)
    e2 = u * u
    e2 += 1.0
    u += u
    u /= e2
    # psi: the truncated sphere's share of the punch compliance, 1 at lambda -> 0, 0 at lambda = 1 (its exponent kept
    # >= 0.05, psi_exponent's lower bound, for any constants the fit may try)
    psi = power_from_log(t.log_one_lam, np.maximum(p[0] + p[17] * u + p[18] * t.soft, 0.05))
    psi *= 1.0 + p[1] * lam * one_lam
    # Phi: the punch under a stiff bond -> 1 at beta = 1 -> under a soft one.  Stiff side: Mossakovskii's bonded
    # rigid punch exactly as beta -> 0 (the FE's neck at lambda = 0.02, Ep/Eb = 0.01 matches it within 1.3 %),
    # reached as (1 - beta)^p2, p2 >= 1 (_LO: a power below 1 is a cusp at Ep = Eb, an infinite slope in ln(Ep/Eb)
    # that the evaluator's spline cannot follow); soft side: a gain fading in over ln(beta).  The bonded punch's
    # gain is the disc holding the face's radial contraction, by its in-plane (membrane) stiffness E_b t against the
    # face's E_p lambda (both faces contract alike, so the bond's shear does not hold them): the gain times rho/(1 +
    # rho), rho = p20 (g + w)/(beta lambda), g + w about the lens's mean thickness; -> 1 as beta -> 0 or lambda -> 0
    # at fixed g, so the bonded-punch limits stay exact.  Without it a thin disc ten times stiffer than the spheres
    # was held as a rigid one: +4.0 % at Rb/Rp 0.045-0.065, Ep/Eb 0.1, Lc/Rp 0.001, nu 0.1, the fit nodes' worst
    # (+1.4 % at nu 0.25 and +0.3 % at 0.4, as Mossakovskii's gain falls, 7.5 / 4.0 / 0.9 %), less with the gap
    phi = np.ones_like(beta)
    k = t.stiff_at
    if k.size:
        bk = beta.take(k)
        rho = gap.take(k) + t.w.take(k)
        rho *= p[20]
        rho /= bk * lam.take(k)
        gain = power_from_log(np.log(1.0 - bk), p[2])
        gain *= rho / (1.0 + rho)
        phi[k] += gain * (1.0 / bonded_punch_ratio(nu.take(k)) - 1.0)
    k = np.flatnonzero(t.soft != 0)
    if k.size:
        # tanh(y) = (1 - e^-2y)/(1 + e^-2y), y > 0: one exp (np.tanh costs ~15 ns a point here, exp ~5.5)
        e = log_beta.take(k) / (-0.5 * p[4])  # -2y, y = ln(beta)/p4 as before
        np.exp(e, out=e)
        phi[k] += (1.0 - e) / (1.0 + e) * (p[3] - 1.0)
    # the caps under a soft bond: a load concentrated near the axis spreads in them (shorter columns), and once they
    # are deep against the loaded radius a (below) it spreads as in a half-space, whose compliance carries the
    # (1 - nu_p^2) a column's lacks (the truncated sphere's Poisson fade the other way round): times 1 - nu^2 chi
    # soft w/(w + a), 1 for a stiff bond or a small one.  Without it the thin lens reaching the equator under a very
    # soft bond was too soft the more the higher nu, the fit nodes' worst: -3.98 % at Rb/Rp 0.993, Ep/Eb 100, Lc/Rp
    # 0.001, nu 0.4 (-2.3 % at nu 0.1), where the caps carry the central columns' compliance; -3.2 % with it
    chi = beta / (beta + p[9])
    lam2 = t.lam2
    eta = loaded_radius_ratio(lam2 / gap)
    eta *= lam  # the loaded radius a under a soft lens
    a_layer2 = eta * eta
    spread = p[10] * t.w  # the caps' spreading (below), kappa w, before eta becomes w/(w + a)
    spread /= eta + spread
    eta += t.w
    np.divide(t.w, eta, out=eta)
    eta *= nu * nu
    eta *= chi
    eta *= t.soft
    eta = 1.0 - eta
    # the load spreads in the caps as a cone: a cap of depth w loaded over the radius a, its section widening as pi (a
    # + kappa z)^2, has the compliance int_0^w dz/(pi (a + kappa z)^2) = w/(pi a (a + kappa w)), a/(a + kappa w) of
    # the column's of section pi a^2 (kappa: cap_spread, the cone's slope, 1 at the classical 45 deg): times 1 - chi
    # soft kappa w/(a + kappa w).  A constant factor before (cap_factor, fitted 0.36) shortened a shallow cap's columns
    # as much as a deep one's: the thin lens under a very soft bond (Ep/Eb 100, Lc/Rp 0.001, every nu pair) was +1.5 %
    # too stiff at Rb/Rp 0.35-0.45 and 3-4 % too compliant at 0.98-0.9985 (-3.97 % at 0.98, nu_p 0.25, nu_b 0.1, the
    # unseen maximum), where a ~ 0.3 and w ~ 0.8; with the cone (kappa fitted 0.88, a 41-deg spread) -2.7 % at most
    # there (0.82-0.92), and the unseen maximum 3.97 -> 3.53 %, median 0.62 -> 0.55 %, for no constant more
    spread *= chi * t.soft
    eta *= 1.0 - spread
    # f(r): the lens's local confinement (module docstring), reduced by the spheres' own compliance to the layer's
    # pressure (S M_b/(E_p beta) against 1, which is what leaves a much stiffer bond unconfined); the contrast is the
    # bond's lateral strain in excess of the sphere's face's (Terms.bond_contrast: a half-space's face stretches where
    # the bond is small, a cylinder's contracts by nu_p at lambda = 1, where it is 1 - nu_p/(nu_b beta), 0 for the
    # homogeneous cylinder).  R: its effect on the core
    R, _ = local_confinement(p[12], p[13], p[5], t, eta, t.bond_contrast, mean=False)
    # the truncated sphere's loaded radius: the whole disc under a stiff bond; under a soft one, where the lens's
    # columns carry the load, p ~ 1/t(r) ~ 1/(g + r^2): the radius of the rigid punch as compliant as a half-space
    # under that pressure (loaded_radius_ratio, over a uniform load's: 1 for a flat layer).  The second moment of 1/t
    # over the disc, 2 (lam^2/ln(1 + lam^2/g) - g), before, is ruled by the pressure's far tail (1.47 times this
    # radius at lam^2/g = 300) and left the fit's largest broad bias, +4 to +5 % at Rb/Rp 0.27-0.57, Ep/Eb 31.6-100,
    # Lc/Rp 0.001, nu 0.1 on the fit nodes; with this radius the gap's widening by the spheres' deflection that it
    # had (g' = g + c (1 - nu^2)(f/beta) sqrt(g')) was fitted to c = 0, and was dropped (a_layer2 above)
    a_eff = np.sqrt((1.0 - chi) * lam2 + chi * a_layer2)
    # the punch's (1 - nu^2) of a half-space fades towards the 1 of a cylinder in uniaxial stress as the disc covers
    # the section, the sooner the more uniform the load; under a stiff bond the truncated sphere, a layer of height
    # ~s_a bonded to the disc on one face, is confined at S = lam/(4 s_a) (its thin-layer limit as lam -> 1) times
    # the spheres' contrast 1 - nu_b beta/nu_p (1 - beta for nu_b = nu_p) to a power: a disc restrains the sphere
    # only once it is much the stiffer
    # (the fade under a rigid punch or a soft lens, a constant beside p16 u, was fitted to 1.6e-41 and dropped: the
    # half-space's factor fades only under a uniform load)
    if p[16] > 0:  # (1 - lam^2)^fade = s_a^(2 fade), by the torsion's ln s_a (u in (0, 1]; 0^0 := 0 at lam = 1,
        fade = power_from_log(t.log_sa, np.maximum(2.0 * p[16] * u, 1e-300))  # where psi = 0 anyway)
    else:  # no fade
        fade = np.ones_like(lam)
    Cs = (1.0 - nu * nu * fade) / (2.0 * a_eff) * psi * phi
    # a bond of another Poisson ratio than the spheres' drags the sphere's face outwards (nu_b > nu_p) or less
    # (Terms.face_drag, no constant: 1 for nu_b = nu_p, and as beta -> 0).  The residual with nu_b != nu_p (the
    # atlas's four unequal pairs against their equal neighbours) asked for it: the FE's ln kn grows with nu_b at fixed
    # nu_p by about 0.33 beta per unit nu_b at beta <= 0.1, whatever the gap, for Rb/Rp < 0.7, the form's not at all;
    # and for soft bonds, where the spheres carry 80-95 % of the compliance, 2-3.5 % more than the form's from nu_b
    # 0.25 to 0.4 (nu_p 0.25).  The first-order Mossakovskii size takes about a third of the stiff side's and half
    # the soft side's; the fit cannot size it (0 on its equal pairs), so it is not fitted
    if (drag := t.face_drag) is not None:
        Cs /= drag
    k = np.flatnonzero(t.sphere_contrast != 0)
    if k.size:
        contrast = power_from_log(np.log(t.sphere_contrast.take(k)), p[19])
        S = lam.take(k) / (4.0 * np.maximum(t.sa.take(k), 1e-300)) * contrast
        Cs[k] /= confined_fast(S, nu.take(k), t.m_nu.take(k))
    # the rim: a bond reaching the equator (lambda -> 1) stiffer than the particles carries load through the
    # sphere's thin wedge next to the loaded section, the stiffer the more the sphere is confined there; 0 where
    # the bond is not stiffer (computed only where it is).  It grows as a power of ln(Eb/Ep): the FE at Rb/Rp = 1,
    # Lc/Rp 0.3, nu 0.25 need K_rim = kn - K_c of 0.084, 0.47, 1.25, 2.34 at Ep/Eb 0.316, 0.1, 0.0316, 0.01, which
    # is 0.06 ln(Eb/Ep)^2.4 within 6 %, where its ratio to Eb/Ep - 1 falls from 0.05 to 0.02 (the power of Eb/Ep - 1
    # before left -4 % and +5 % at Ep/Eb 0.316 and 0.0316 there).  Its reach is the annulus outside the bond over the
    # bond's radius, (1 - lambda)/lambda, so that it vanishes for a small bond (exp(-sqrt(1/p7)) did not: it
    # stiffened the core of a stiff neck at lambda = 0.02 by ~20 %); its width p7 (M_p/G_p)^p14 (p7 >= 1e-3, see _LO)
    # grows with the sphere's confinement, as a confined layer's pressure reaches the further from its free edge the
    # larger M/G (over t sqrt(M/(12 G)) in the rigid-plate solution): with the width alone the FE at Ep/Eb 0.01,
    # Rb/Rp 0.98-0.993 were 4 % too stiff at nu 0.1 and 3 % too compliant at 0.4, the rim rising too soon for a
    # sphere of low nu and too late for a nearly incompressible one
    rim = np.zeros_like(lam)
    k = t.stiff_at
    if k.size:
        # m^p11 (-ln beta)^p8 exp(-sqrt(...)) as one exp (np.power costs ~19 ns a point, log and exp 6)
        lm = np.log(t.m_nu.take(k))
        e = p[11] * lm
        e += p[8] * np.log(-log_beta.take(k))
        lm += np.log(2.0 * (1.0 + nu.take(k)))  # ln(M/G)
        lm *= -0.5 * p[14]
        np.exp(lm, out=lm)
        lm *= np.sqrt(one_lam.take(k) / (p[7] * lam.take(k)))
        e -= lm
        rim[k] = p[6] * np.exp(e, out=e)
    core = _core_columns(t.sa, t.w, gap, beta, eta)
    core *= R
    core += rim
    return 1.0 / (2.0 * Cs + 1.0 / core)


def skeleton(lam, beta, gap, nu, nub=None) -> np.ndarray:
    """The decomposition with no fitted constant: :math:`\\psi = 1-\\lambda`, :math:`\\Phi = f = 1`."""
    nub = nu if nub is None else nub
    lam, beta, gap, nu = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (lam, beta, gap, nu)))
    Cs = (1.0 - nu**2) / (2.0 * lam) * (1.0 - lam)
    return 1.0 / (2.0 * Cs + 1.0 / core_columns(lam, gap, beta))


@lru_cache(maxsize=1)
def constants() -> dict:
    """The fitted constants and their provenance, from :data:`CONSTANTS_FILE`."""
    return json.loads(CONSTANTS_FILE.read_text())


def reference_constants() -> list[float]:
    """The constants of the atlas evaluator's reference (:data:`REFERENCE_RIM_WIDTH_FLOOR`): the record's
    ``evaluator_reference`` ``normal`` entry where there is one, else the closed form's; in :data:`PARAMETER_NAMES`
    order (``KeyError``/``OSError`` if neither is packaged)."""
    rec = constants().get("evaluator_reference", {}).get("normal") or constants()["closed_form"]
    return [rec["constants"][n] for n in PARAMETER_NAMES]


def kn(lam, beta, gap, nu, nub=None, params=None) -> np.ndarray:
    """Normalised normal stiffness :math:`K_n/(E_p R_p)` of the closed form (broadcasts; no range check here)."""
    if params is None:
        params = [constants()["closed_form"]["constants"][n] for n in PARAMETER_NAMES]
    p = np.asarray(params, dtype=float)
    return _evaluate(p, lam, beta, gap, nu, nu if nub is None else nub)


# --- the fit -------------------------------------------------------------------------------------------

#: starting values and bounds of the constants (physical: exponents and gains positive)
#: the rim's width is bounded below by 1e-3, the narrowest rim the atlas's nodes next to the equator resolve (Rb/Rp
#: 0.98, 0.993, 0.9985, 0.9999, 1: at width 1e-3 the rim reaches 0.73 of its value at the last node but one, 1 -
#: Rb/Rp = 1e-4).  It was 0.05 while the atlas had no node between Rb/Rp 0.92 and 1, where a narrower rim was a cliff
#: between the nodes (FE at Rb/Rp 0.96-0.998, Ep/Eb 0.01 and 0.1: -35 % at width 1e-4); with those nodes the fit puts
#: it inside the bounds (tests/test_surrogate.py holds the rise before the equator to the FE's)
#: stiff_power is bounded below by 1 (see kn_block's Phi): with the plate's rigidity the fit put it at 0.40, a cusp at
#: Ep = Eb that took the evaluator's check points from 0.19 to 0.84 % (worst Rb/Rp 0.056, Ep/Eb 0.69); at 1 the fit
#: half is as good (3.973 / 0.667 -> 3.976 / 0.665 % max / median).  cap_spread starts at cap_factor's 0.8: from 1 the
#: fit on data moved by 1e-9 (tests/test_closed_form_fit.py) fell into a basin with psi_exponent on its bound (0.0157)
_START = np.array([0.55, 0.0, 2.0, 1.08, 2.0, 1.0, 0.5, 0.1, 2.0, 10.0, 0.8, 1.0, 1.0, 0.5, 0.0, 1.0,
                   1.0, 0.0, 0.0, 1.0, 1.0])
_LO = np.array([0.05, -2.0, 1.0, 0.8, 1.0, 0.0, 0.0, 1e-3, 0.3, 0.01, 0.01, -5.0, 0.1, 0.0, -3.0, 0.05,
                -0.4, -0.4, -0.4, 0.2, 1e-3])
#: The atlas evaluator (surrogate.evaluator) interpolates ln(k_FE/reference) by cubic splines through the nodes; its
#: reference is this form refitted with the rim's width at least this (``evaluator_reference`` in CONSTANTS_FILE,
#: the rule atlas_fit) where the closed form's is narrower.  A reference is only something to interpolate against, not
#: the user's formula: what it must be is smooth at the atlas's node spacing, so that the residual is.  The rim rises
#: as exp(-sqrt((1 - lam)/(lam w))), w the width times (M_p/G_p)^p14: the closed form's fitted 0.0023 (w 0.009-0.04
#: over nu 0.1-0.4) puts that rise between the nodes Rb/Rp 0.993 and 0.9985 (1 - lam 7e-3 and 1.5e-3), which a
#: spline cannot follow at low nu.  0.05 is the bound of before (set while the atlas had no node between 0.92 and 1),
#: not tuned: the refit puts p14 at -0.45, w 0.035-0.022 over nu 0.1-0.4, no rim narrower than the node gap there.
#: Evaluator max % on the 24 FE check points in Rb/Rp 0.98-1: 0.59 with the closed form as its reference, 0.37 with
#: this one (0.44 before branch h21-kn); on the 100 uniform ones 0.19 either way (docs/atlas.md)
REFERENCE_RIM_WIDTH_FLOOR = 0.05
_RIM_WIDTH = PARAMETER_NAMES.index("rim_width")
_HI = np.array([3.0, 2.0, 20.0, 1.5, 20.0, 100.0, 100.0, 1.0, 5.0, 1e4, 100.0, 10.0, 10.0, 5.0, 5.0, 20.0,
                10.0, 3.0, 3.0, 10.0, 1e3])


def relative_errors(params, points: dict, k_fe) -> np.ndarray:
    """closed form / FE - 1 at ``points`` (a dict of arrays: bond_radius_ratio, modulus_ratio, gap_ratio,
    poisson, poisson_bond)."""
    k = _evaluate(np.asarray(params, dtype=float), points["bond_radius_ratio"], points["modulus_ratio"],
                  points["gap_ratio"], points["poisson"], points["poisson_bond"])
    return k / np.asarray(k_fe, dtype=float) - 1.0


#: the norm stage's tolerances (scipy's least_squares, trust-region reflective): it stops when the cost changes by less
#: than ``ftol`` relative over a step, or the step is below ``xtol`` relative to the constants, or the scaled gradient
#: below ``gtol``.  The FE values carry rtol 1e-3 and the constants are wanted to far less than that moves them: at
#: 1e-12 the 3150 fit nodes end on ``ftol`` after 23 Jacobians (6 s here), first-order optimality 3.9e-6 of a cost
#: that starts near 1/2, and a refit on data moved by 1e-9 (random signs) moves every constant inside its bounds by
#: 2.4e-7 relative at most (tests/test_closed_form_fit.py on a subset).  At 1e-10 the stop was 6e-6 short of that in
#: the flattest direction (phi_soft/phi_width), and two environments' fits 1.1e-5 apart; 1e-14 costs 2 Jacobians
#: more and moves phi_width by 1e-6.  ``max_nfev`` is only a guard
FIT_TOLERANCES = {"ftol": 1e-12, "xtol": 1e-12, "gtol": 1e-12, "max_nfev": 2000}


def fit(points: dict, k_fe, start=None, power: float = 4.0,
        rim_width_floor: float | None = None) -> tuple[np.ndarray, dict]:
    r"""Fit the constants to FE values in two stages: a soft-l1 least-squares fit of the log-ratios (robust
    start), then the minimum of their ``power``-norm (``power`` 4 leans towards the largest errors without
    giving up the median; 2 would be least squares, infinity minimax).

    The norm's minimum is a least-squares problem of its own: :math:`\sum |r|^p = \sum (|r|^{p/2})^2`, smooth for
    :math:`p \ge 2`, solved by ``least_squares`` with a central-difference Jacobian and :data:`FIT_TOLERANCES`
    (L-BFGS-B on the norm with forward-difference gradients, as before, stopped at its evaluation limit, 15,000, with
    the norm's relative change per relative change of a constant still up to 6e-3 inside the bounds (stiff_power,
    psi_exponent, spread): the constants depended on where it stopped).  ``info`` holds
    each stage's status and message, the evaluations, and the first-order optimality (the largest component of the
    gradient of the final cost projected on the bounds).  ``rim_width_floor``: the rim width's lower bound (and
    start, if below) raised to it (:data:`REFERENCE_RIM_WIDTH_FLOOR`)."""
    from scipy.optimize import least_squares

    k_fe = np.asarray(k_fe, dtype=float)
    x0 = np.array(_START if start is None else start, dtype=float)
    lo = _LO.copy()
    if rim_width_floor is not None:
        lo[_RIM_WIDTH] = rim_width_floor
        x0[_RIM_WIDTH] = max(x0[_RIM_WIDTH], rim_width_floor)

    def log_ratio(p):
        return np.log1p(relative_errors(p, points, k_fe))

    first = least_squares(log_ratio, x0, bounds=(lo, _HI), loss="soft_l1", f_scale=0.01, x_scale="jac")
    half = 0.5 * power
    # the residuals in units of the first stage's norm, over sqrt(n): the cost starts near 1/2 whatever the power and
    # the number of points, so that gtol (on the gradient, not relative to the cost) means the same for every fit
    scale = float(np.mean(np.abs(log_ratio(first.x)) ** power) ** (1.0 / power))
    root_n = np.sqrt(k_fe.size)

    def powered(p):
        r = np.abs(log_ratio(p))
        return (r / scale) ** half / root_n if np.all(np.isfinite(r)) else np.full_like(r, 1e3)

    def norm(p):
        return float(scale * np.sum(powered(p) ** 2) ** (1.0 / power))

    second = least_squares(powered, first.x, bounds=(lo, _HI), jac="3-point", x_scale="jac", **FIT_TOLERANCES)
    best = second.x if norm(second.x) <= norm(first.x) else first.x
    return best, {"stage1": str(first.message), "stage2": str(second.message),
                  "status1": int(first.status), "status2": int(second.status),
                  "nfev": int(first.nfev + second.nfev), "njev2": int(second.njev),
                  "optimality2": float(second.optimality),
                  "objective": f"mean(|ln(k/k_FE)|^{power:g})^(1/{power:g})", "objective_value": norm(best)}


def error_summary(err: np.ndarray, points: dict) -> dict:
    """max |error|, median |error| and where the maximum sits."""
    err = np.asarray(err, dtype=float)
    i = int(np.nanargmax(np.abs(err)))
    return {"n": int(np.isfinite(err).sum()), "max_abs_rel_error": float(np.abs(err[i])),
            "median_abs_rel_error": float(np.nanmedian(np.abs(err))),
            "worst_signed": float(err[i]),
            "worst_at": {k: float(np.asarray(v)[i]) for k, v in points.items()}}
