r"""Hyperelastic laws of the finite-strain axisymmetric model, and their closed forms at the cylinder limit.

Split from :mod:`bondcontact.fem.nonlinear` (which re-exports every name): the laws act on arrays of
the five nonzero components of :math:`H = F - I` at quadrature points and know nothing of meshes.

Material laws (:data:`LAWS`), each with the Lamé parameters of each
material's (E, nu) and each linearising at :math:`F = I` to Hooke's law with
the same :math:`(\lambda, \mu)`, so at small strain each *is* the linear
model (and its tangent at :math:`u = 0` is the linear stiffness matrix):

``neo_hookean`` (the default), compressible neo-Hookean,

.. math::  W = \tfrac{\mu}{2}(\operatorname{tr} F^T F - 3) - \mu \ln J
           + \tfrac{\lambda}{2} (\ln J)^2, \qquad
           P = \mu (F - F^{-T}) + \lambda \ln J\, F^{-T};

its :math:`-\ln J` terms make the energy blow up as :math:`J \to 0^+`.
:math:`P` is evaluated from :math:`H = F - I` without the cancellation of
:math:`F - F^{-T}` at small strain (``log1p`` for :math:`\ln J`), so tiny
overlaps keep full precision.

``saint_venant_kirchhoff``: Hooke's law between the Green-Lagrange strain
and the second Piola-Kirchhoff stress,

.. math::  E = \tfrac12 (F^T F - I), \qquad S = \lambda \operatorname{tr} E\, I
           + 2 \mu E, \qquad P = F S,

the law a total-Lagrangian code gets from "linear elastic material, large
deflections".  Its energy stays finite as :math:`J \to 0` and its uniaxial
compressive force peaks at a stretch of :math:`1/\sqrt{3}` and falls beyond,
so it loses ellipticity in strong compression; at the strains here (a few %)
it is well posed.  ANSYS (the paper's code) does something else for
"linear elastic + NLGEOM": a hypoelastic rate form, the rotated Cauchy stress
integrated from increments of logarithmic strain (ANSYS Mechanical APDL
Theory Reference, Sect. 3.2 "Large Strain"), which is path-dependent and has
no stored energy, so it cannot be written as a law of this module; on a
rotation-free, coaxial path it is :math:`\sigma = \lambda \operatorname{tr}(\ln V) I
+ 2\mu \ln V`, and :func:`rate_form_cylinder_force` gives its closed form at
the cylinder limit.  To first order in the strain all three agree; the
second-order term, which is the whole of Fig. 9's "nonlinearity", differs
even in sign (:func:`uniaxial_cylinder_force`).

"""

from __future__ import annotations

import math

import numpy as np

from ..case import BondedPair, ParameterError, check
from .result import check_choice

__all__ = ["COMPONENTS", "NewtonError", "displacement_gradient", "neo_hookean", "saint_venant_kirchhoff",
           "green_lagrange_strain", "jacobian_minus_one", "LAWS", "check_law", "uniaxial_cylinder_force",
           "rate_form_cylinder_force"]

#: the nonzero components (i, j) of F, H, P and dF in axisymmetry, in this order.
COMPONENTS = ((0, 0), (0, 1), (1, 0), (1, 1), (2, 2))
class NewtonError(RuntimeError):
    """Newton-Raphson did not converge, or the deformation turned an element inside out."""



# ---------------------------------------------------------------------------
# kinematics and the material law at quadrature points (arrays (5, nel, nqp))

def displacement_gradient(w, r) -> np.ndarray:
    """The five nonzero components of H = F - I of a vector field ``w`` (DiscreteField) at radii ``r``."""
    g = w.grad
    return np.array([g[0][0], g[0][1], g[1][0], g[1][1], w[0] / r])  # a DiscreteField is its own value


def neo_hookean(H: np.ndarray, lam: float, mu: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """First Piola-Kirchhoff stress P (5, ...), tangent dP/dF (5, 5, ...) and J of the compressible neo-Hookean law.

    ``H`` holds the components :data:`COMPONENTS` of F - I.  Raises
    :class:`NewtonError` if J <= 0 anywhere.
    """
    h11, h12, h21, h22, h33 = H
    d2m1 = h11 + h22 + h11 * h22 - h12 * h21  # det of the (r, z) block, minus 1
    det2 = 1.0 + d2m1
    Jm1 = d2m1 + h33 + h33 * d2m1
    J = 1.0 + Jm1
    if not np.all(J > 0.0):
        raise NewtonError(f"deformation with J <= 0 (min J = {float(np.min(J)):.3g}): an element is turned inside out")
    lnJ = np.log1p(Jm1)
    # G = F^-T, and G - I without cancellation
    cross = h12 * h21 - h11 * h22
    Gm = np.array([(cross - h11) / det2, -h21 / det2, -h12 / det2, (cross - h22) / det2, -h33 / (1.0 + h33)])
    G = Gm.copy()
    G[[0, 3, 4]] += 1.0
    P = mu * (H - Gm) + lam * lnJ * G
    # A_ijkl = mu d_ik d_jl + lam G_ij G_kl + (mu - lam lnJ) G_il G_kj
    full = np.zeros((3, 3) + H.shape[1:])
    for a, (i, j) in enumerate(COMPONENTS):
        full[i, j] = G[a]
    A = lam * G[:, None] * G[None, :]
    c = mu - lam * lnJ
    for a, (i, j) in enumerate(COMPONENTS):
        A[a, a] += mu
        for b, (k, l) in enumerate(COMPONENTS):
            A[a, b] += c * full[i, l] * full[k, j]
    return P, A, J


def jacobian_minus_one(H: np.ndarray) -> np.ndarray:
    """J - 1 = det F - 1 from the components of H, without cancellation."""
    h11, h12, h21, h22, h33 = H
    d2m1 = h11 + h22 + h11 * h22 - h12 * h21
    return d2m1 + h33 + h33 * d2m1


def _full(H: np.ndarray) -> np.ndarray:
    """The 3 x 3 tensor (3, 3, ...) from its :data:`COMPONENTS`."""
    full = np.zeros((3, 3) + H.shape[1:])
    for a, (i, j) in enumerate(COMPONENTS):
        full[i, j] = H[a]
    return full


def green_lagrange_strain(H: np.ndarray) -> np.ndarray:
    """E = (H + H^T + H^T H)/2 (3, 3, ...) from the components of H = F - I."""
    Hf = _full(H)
    return 0.5 * (Hf + np.swapaxes(Hf, 0, 1) + np.einsum("ki...,kj...->ij...", Hf, Hf))


def saint_venant_kirchhoff(H: np.ndarray, lam: float, mu: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """P (5, ...), dP/dF (5, 5, ...) and J of St Venant-Kirchhoff: S = lam tr(E) I + 2 mu E, P = F S.

    ``A_iJkL = d_ik S_JL + lam F_iJ F_kL + mu (F F^T)_ik d_JL + mu F_iL F_kJ``.
    Raises :class:`NewtonError` if J <= 0 anywhere (the law itself would not).
    """
    J = 1.0 + jacobian_minus_one(H)
    if not np.all(J > 0.0):
        raise NewtonError(f"deformation with J <= 0 (min J = {float(np.min(J)):.3g}): an element is turned inside out")
    E = green_lagrange_strain(H)
    S = 2.0 * mu * E
    trE = E[0, 0] + E[1, 1] + E[2, 2]
    for i in range(3):
        S[i, i] += lam * trE
    F = _full(H)
    for i in range(3):
        F[i, i] += 1.0
    P = np.einsum("ik...,kj...->ij...", F, S)
    FFt = np.einsum("ik...,jk...->ij...", F, F)
    A = np.zeros((5, 5) + H.shape[1:])
    for a, (i, j) in enumerate(COMPONENTS):
        for b, (k, l) in enumerate(COMPONENTS):
            A[a, b] = lam * F[i, j] * F[k, l] + mu * F[i, l] * F[k, j]
            if i == k:
                A[a, b] += S[j, l]
            if j == l:
                A[a, b] += mu * FFt[i, k]
    return np.array([P[i, j] for i, j in COMPONENTS]), A, J


#: material law name -> (H, lam, mu) -> (P, dP/dF, J); see the module docstring.
LAWS = {"neo_hookean": neo_hookean, "saint_venant_kirchhoff": saint_venant_kirchhoff}


def check_law(law: str) -> str:
    return check_choice("law", law, tuple(LAWS))



def _cylinder(case: BondedPair, overlap_ratio: float) -> tuple[float, float, float]:
    """(axial stretch, lam, mu) of the half model as a cylinder in uniaxial stress; refuses other cases."""
    from skfem.models.elasticity import lame_parameters

    if case.bond_radius_ratio != 1.0 or case.modulus_ratio != 1.0 or case.poisson != case.poisson_bond:
        raise ParameterError(f"the uniaxial closed form needs Rb/Rp = 1 and one material, got {case.label()}")
    zc = case.Rp * (1.0 + 0.5 * case.gap_ratio)
    lz = 1.0 - 0.5 * check("overlap_ratio", overlap_ratio) * case.Rp / zc
    return lz, *lame_parameters(case.Ep, case.poisson)


def uniaxial_cylinder_force(case: BondedPair, overlap_ratio: float, law: str = "neo_hookean") -> float:
    r"""Closed-form force (N) of the half model of ``law`` when it is a cylinder in uniaxial stress.

    At Rb/Rp = 1 and one material (Ep = Eb, equal nu) the half model is the
    cylinder :math:`r \le R_p`, :math:`0 \le z \le z_c = R_p + L_c/2`, and
    with the loaded section free to slide the deformation is homogeneous:
    axial stretch :math:`\lambda_z = 1 - u/z_c`, lateral stretch
    :math:`\lambda_r` from :math:`P_{rr} = 0`, force
    :math:`F = -\pi R_p^2 P_{zz}` (first Piola-Kirchhoff: the reaction on the
    reference section).  The linear model gives :math:`F = E \pi R_p^2 (1 - \lambda_z)`.

    ``neo_hookean``: :math:`P_{rr} = \mu(\lambda_r - 1/\lambda_r) + \lambda \ln J/\lambda_r = 0`
    with :math:`J = \lambda_r^2\lambda_z` (solved for :math:`\lambda_r`),
    :math:`P_{zz} = \mu(\lambda_z - 1/\lambda_z) + \lambda \ln J/\lambda_z`
    (from :func:`neo_hookean`'s P; at nu = 0, :math:`\lambda_r = 1` and
    :math:`F = \pi R_p^2 \tfrac{E}{2}(1/\lambda_z - \lambda_z)`, i.e.
    :math:`F/F_{lin} = 1 + \varepsilon/2 + O(\varepsilon^2)` with :math:`\varepsilon = 1 - \lambda_z`).

    ``saint_venant_kirchhoff``: :math:`S_{rr} = \lambda(2E_r + E_z) + 2\mu E_r = 0`
    gives :math:`E_r = -\nu E_z` and then :math:`S_{zz} = E\, E_z` with
    :math:`E_z = (\lambda_z^2 - 1)/2`, so :math:`P_{zz} = \lambda_z S_{zz}` and

    .. math::  F = \pi R_p^2 E\, \lambda_z (1 - \lambda_z^2)/2, \qquad
               F/F_{lin} = (1 - \varepsilon)(1 - \varepsilon/2)
               = 1 - \tfrac32\varepsilon + \tfrac12\varepsilon^2,

    the same for every nu: it softens in compression.
    """
    check_law(law)
    lz, lam, mu = _cylinder(case, overlap_ratio)
    if law == "saint_venant_kirchhoff":
        return math.pi * case.Rp**2 * case.Ep * lz * (1.0 - lz * lz) / 2.0
    from scipy.optimize import brentq

    lr = 1.0 if lam == 0.0 else brentq(lambda x: mu * (x - 1.0 / x) + lam * math.log(x * x * lz) / x,
                                       1.0, 1.0 / lz, xtol=1e-15, rtol=4 * np.finfo(float).eps)
    Pzz = mu * (lz - 1.0 / lz) + lam * math.log(lr * lr * lz) / lz
    return -math.pi * case.Rp**2 * Pzz


def rate_form_cylinder_force(case: BondedPair, overlap_ratio: float) -> float:
    r"""Closed-form force (N) at the cylinder limit of ANSYS's "linear elastic + large deflection" (NLGEOM,ON).

    Not a law of this module (it has no stored energy; see the module
    docstring): the rotated Cauchy stress is integrated from increments of
    logarithmic strain with the constant Hooke tensor.  In uniaxial
    compression nothing rotates and the principal axes stay put, so it
    integrates to :math:`\sigma = \lambda \operatorname{tr}(\ln V) I + 2\mu \ln V`
    exactly: :math:`\sigma_{rr} = 0` gives :math:`\ln\lambda_r = -\nu\ln\lambda_z`,
    :math:`\sigma_{zz} = E\ln\lambda_z`, and the force on the current section
    :math:`\pi R_p^2\lambda_r^2` is

    .. math::  F = \pi R_p^2 E\, (-\ln\lambda_z)\, \lambda_z^{-2\nu}, \qquad
               F/F_{lin} = 1 + (\tfrac12 + 2\nu)\,\varepsilon + O(\varepsilon^2).
    """
    lz, _, _ = _cylinder(case, overlap_ratio)
    return math.pi * case.Rp**2 * case.Ep * (-math.log(lz)) * lz ** (-2.0 * case.poisson)
