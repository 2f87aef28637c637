r"""The terms the closed forms of every load share, computed once per block of pairs: :class:`Terms` (split from
:mod:`bondcontact.surrogate.closed_form`, which re-exports it).

The inputs normalised as in :mod:`~bondcontact.surrogate.closed_form` (:math:`E_p = R_p = 1`, :math:`\lambda =
R_b/R_p`, :math:`\beta = E_p/E_b`, :math:`g = L_c/R_p`, :math:`\nu_p`, :math:`\nu_b`), the bond's edge
(:func:`edge`), the lens's mean-thickness shape factor (:func:`shape_factor`), the moduli and the contrasts; the
normal load's (:func:`~.closed_form.kn_block`) and the lateral loads'
(:func:`~.closed_form_lateral.evaluate_block`) closed forms take them from one :class:`Terms`.
"""

from __future__ import annotations

from functools import cached_property

import numpy as np

from .confinement import bonded_punch_ratio, confined_ratio, shaped

__all__ = ["Terms", "edge", "power_from_log", "shape_factor"]


def edge(lam):
    """(lam^2, s_a, w): the bond's edge at height s_a = sqrt(1 - lam^2), w = 1 - s_a without cancellation."""
    lam2 = lam * lam
    sa = np.sqrt(np.maximum(1.0 - lam2, 0.0))
    return lam2, sa, lam2 / (1.0 + sa)


class Terms:
    """A block of equal pairs: the five normalised inputs, broadcast and flattened, and the terms the closed
    forms of every load share (the bond's edge, the lens's shape factor, the moduli), each computed once, on
    first use.  :func:`~.closed_form.kn` and :func:`~.closed_form_lateral.evaluate` build one per call;
    :func:`bondcontact.stiffness` builds one per block of pairs and hands it to every load."""

    def __init__(self, lam, beta, gap, nu, nub=None):
        nub = nu if nub is None else nub
        arrays = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (lam, beta, gap, nu, nub)))
        self.shape = arrays[0].shape
        self.lam, self.beta, self.gap, self.nu, self.nub = (np.ravel(a) for a in arrays)
        #: intermediate values several loads' closed forms share, by name (filled by them on first use)
        self.memo: dict = {}

    def shaped(self, value: np.ndarray) -> np.ndarray:
        """``value`` (one per pair, flat) in the shape of the inputs."""
        return shaped(value, self.shape)

    @cached_property
    def edge(self):
        return edge(self.lam)

    @property
    def lam2(self):
        return self.edge[0]

    @property
    def sa(self):
        return self.edge[1]

    @property
    def w(self):
        return self.edge[2]

    @cached_property
    def one_lam(self):
        return 1.0 - self.lam

    @cached_property
    def log_one_lam(self):  # ln(1 - lam), -inf at lam = 1: the normal's and the shear's psi, by power_from_log
        with np.errstate(divide="ignore"):
            return np.log(self.one_lam)

    @cached_property
    def log_sa(self):  # ln s_a: the torsion's and the bending's psi
        with np.errstate(divide="ignore"):
            return np.log(self.sa)

    @cached_property
    def lam3(self):
        return self.lam * self.lam * self.lam  # not np.power: ~18 ns a point

    @cached_property
    def shape_factor(self):
        return _shape_factor(self.lam, self.lam2, self.gap, self.sa, self.w)

    @cached_property
    def soft(self):  # 0 for a bond at least as stiff as the particles
        return np.maximum(1.0 - 1.0 / self.beta, 0.0)

    @cached_property
    def stiff(self):  # 0 for a bond at most as stiff as the particles
        return np.maximum(1.0 / self.beta - 1.0, 0.0)

    @cached_property
    def stiff_at(self):  # the pairs whose bond is stiffer than the particles (the normal's Phi and rim, the rims)
        return np.flatnonzero(self.stiff != 0)  # a mask: np.flatnonzero of floats costs ~10x more

    @cached_property
    def bond_contrast(self):
        r"""The bond's lateral strain in excess of the spheres' face it is bonded to, over its own: :math:`(1 +
        e_p/(\nu_b\beta))_+`, :math:`e_p` the face's radial strain per unit stress (:math:`E_p = 1`).  A half-space
        under a disc stretches its surface there (uniform pressure: :math:`(1-2\nu_p)(1+\nu_p)/2`, outwards under
        tension, where the bond contracts), a cylinder in uniaxial stress contracts it by :math:`\nu_p`; the face
        goes from one to the other as the disc covers the section, weighted by :math:`s_a^2 = 1-\lambda^2` (the
        Poisson fade's measure): :math:`1 - \nu_p/(\nu_b\beta)` at :math:`\lambda = 1` (0 for the homogeneous
        cylinder), 1 as :math:`\beta \to \infty`."""
        nu, w2 = self.nu, self.sa * self.sa
        e = 0.5 * (1.0 - 2.0 * nu) * (1.0 + nu)
        e += nu
        e *= w2
        e -= nu
        e /= self.nub * self.beta
        e += 1.0
        return np.maximum(e, 0.0, out=e)

    @cached_property
    def sphere_contrast(self):  # the spheres' in excess of the bond's, over their own: 1 - nu_b beta/nu_p
        return np.maximum(1.0 - self.nub * self.beta / self.nu, 0.0)

    @cached_property
    def face_drag(self):
        r"""The factor dividing the truncated sphere's compliance for a bond of Poisson ratio other than the
        spheres': :math:`1 + \frac{B_p - 1}{e_p}\,\frac{\beta(\nu_b - \nu_p)}{1 + \beta}`, 1 where
        :math:`\nu_b = \nu_p`.  Under a load through a disc a half-space's face contracts radially by :math:`e_p =
        (1-2\nu_p)(1+\nu_p)/2` per unit stress; a bonded rigid disc holds it at 0 and divides the frictionless
        punch's compliance by Mossakovskii's :math:`B_p` (:func:`bonded_punch_ratio`).  The bond expands by
        :math:`\nu_b\beta`; its excess over a bond of the spheres' own ratio, :math:`(\nu_b - \nu_p)\beta`, shared
        between face and bond by their moduli (:math:`1/(1+\beta)` of it imposed on the face), drags the face
        outwards; to first order that moves the compliance as holding :math:`e_p` does, in proportion (Betti: the
        normal displacement a radial traction causes is the radial one a normal load causes).  No fitted constant:
        0 on the fit's equal pairs; :math:`\to 1` as :math:`\beta \to 0` (the bonded rigid punch stays exact)."""
        if self.same_poisson:
            return None
        nu = self.nu
        e_p = 0.5 * (1.0 - 2.0 * nu) * (1.0 + nu)
        out = bonded_punch_ratio(nu) - 1.0
        out /= np.maximum(e_p, 1e-12)  # -> 0 as nu_p -> 1/2 (B_p - 1 is O(e_p^2))
        out *= (self.nub - nu) * self.beta / (1.0 + self.beta)
        out += 1.0
        return out

    @cached_property
    def m_nu(self):
        return confined_ratio(self.nu)

    @cached_property
    def same_poisson(self) -> bool:
        """nu_b = nu_p at every pair (the default): the bond's Poisson terms are the spheres'."""
        return bool(np.array_equal(self.nub, self.nu))

    @cached_property
    def m_nub(self):
        return self.m_nu if self.same_poisson else confined_ratio(self.nub)

    @cached_property
    def Gp(self):  # the particles' shear modulus (E_p = 1)
        return 1.0 / (2.0 * (1.0 + self.nu))

    @cached_property
    def Gb(self):  # the bond's
        return 1.0 / (self.beta * 2.0 * (1.0 + self.nub))


def power_from_log(log_base, exponent) -> np.ndarray:
    """``base ** exponent`` as exp(exponent ln base) from ``log_base`` = ln base (an exponent > 0: 0 at base 0): a
    log shared by the loads and an exp cost ~13 ns a point against np.power's ~19, each power ~1e-15 from it."""
    out = np.multiply(log_base, exponent)
    return np.exp(out, out=out)


def shape_factor(lam, gap) -> np.ndarray:
    """Shape factor of the lens of bond, :math:`S = \\lambda/(2 t_m)`, with its mean thickness over the disc
    :math:`t_m = g + 2 - 4(1 - s_a^3)/(3\\lambda^2)` (:math:`g + \\lambda^2/2` for a small bond)."""
    lam, gap = np.asarray(lam, dtype=float), np.asarray(gap, dtype=float)
    lam2, sa, w = edge(lam)
    return _shape_factor(lam, lam2, gap, sa, w)


def _shape_factor(lam, lam2, gap, sa, w):  # 1 - s_a^3 = w (1 + s_a + s_a^2)
    return lam / (2.0 * (gap + 2.0 - 4.0 * w * (1.0 + sa + sa * sa) / (3.0 * lam2)))
