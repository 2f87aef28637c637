r"""The axisymmetric models' element matrices on scikit-fem's scalar basis, and a basis that is only its dof
numbering until fields are asked for (:func:`bondcontact.fem.axisymmetric.assemble` uses both; the Fourier loads
keep the vector basis' strains, ``axisymmetric.strain_operators``).
"""

from __future__ import annotations

import numpy as np

from .mesher import intorder

__all__ = ["element", "LazyBasis", "full_basis", "scalar_operators", "lame_element_parts"]


def element(element_order: int):
    from skfem import ElementTriP1, ElementTriP2, ElementVector

    return ElementVector(ElementTriP2() if element_order == 2 else ElementTriP1())


class LazyBasis:
    """The vector basis of a mesh as far as the solves need it, scikit-fem's :class:`~skfem.CellBasis` on demand.

    The solves read a basis's dof numbering only (:attr:`N`, :attr:`element_dofs` and the dofs of named
    boundaries, :meth:`get_dofs`): scikit-fem's :class:`~skfem.assembly.Dofs`, the numbering a basis holds.
    Anything else (fields, interpolation) builds the basis itself once, :meth:`full`, and is delegated to it;
    :func:`assemble` no longer needs its basis functions (:func:`lame_element_parts`), which were a fifth of a
    level's assembly.
    """

    def __init__(self, mesh, element_order: int):
        from skfem.assembly import Dofs

        self.mesh, self.element_order = mesh, element_order
        self.dofs = Dofs(mesh, element(element_order))
        self._full = None

    @property
    def N(self) -> int:
        return self.dofs.N

    @property
    def element_dofs(self) -> np.ndarray:
        return self.dofs.element_dofs

    def get_dofs(self, facets):
        """The dofs on ``facets`` (a boundary's name or facet indices), as :meth:`skfem.CellBasis.get_dofs`."""
        return self.dofs.get_facet_dofs(self.mesh.normalize_facets(facets))

    def full(self):
        """scikit-fem's basis of the mesh (built at the first call), on the same :class:`Dofs`."""
        if self._full is None:
            from skfem import Basis

            self._full = Basis(self.mesh, element(self.element_order), intorder=intorder(self.element_order),
                               dofs=self.dofs)
        return self._full

    def __getattr__(self, name):
        if name.startswith("__") or name in ("mesh", "element_order", "dofs", "_full"):
            raise AttributeError(name)
        return getattr(self.full(), name)


def full_basis(basis):
    """scikit-fem's basis of ``basis`` (itself unless it is a :class:`LazyBasis`)."""
    return basis.full() if isinstance(basis, LazyBasis) else basis


def scalar_operators(mesh, element_order: int, q: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(gr, gz, h, W)``: each scalar basis function's d/dr, d/dz and value over r (nel, nqp, nb) at the
    quadrature points of degree ``q``, and the weights 2 pi r |det J| w (nel, nqp).

    The isoparametric map of the mesh's own element (a 6-node triangle's, or the 3-node one's), its Jacobian
    and inverse as scikit-fem forms them (``MappingIsoparametric``, ``ElementH1.gbasis``), evaluated once for
    the scalar element instead of once per component and basis function.
    """
    from skfem.quadrature import get_quadrature

    X, w = get_quadrature(mesh.elem.refdom, q)
    gelem = mesh.elem()
    gdofs = mesh.dofs.element_dofs  # (ng, nel): the geometry's nodes of each element
    ref = [gelem.lbasis(X, i) for i in range(gdofs.shape[0])]
    phi = np.array([b[0] for b in ref])  # (ng, nqp)
    dphi = np.array([b[1] for b in ref])  # (ng, 2, nqp)
    xr, xz = mesh.doflocs[0][gdofs].T, mesh.doflocs[1][gdofs].T  # (nel, ng)
    J00, J01, J10, J11 = xr @ dphi[:, 0], xr @ dphi[:, 1], xz @ dphi[:, 0], xz @ dphi[:, 1]
    det = J00 * J11 - J01 * J10
    r = xr @ phi
    selem = element(element_order).elem
    if type(selem) is not type(gelem):  # a solution element other than the geometry's
        sref = [selem.lbasis(X, i) for i in range(selem.doflocs.shape[0])]
        phi, dphi = np.array([b[0] for b in sref]), np.array([b[1] for b in sref])
    d0, d1 = dphi[:, 0].T, dphi[:, 1].T  # (nqp, nb)
    gr = (J11[:, :, None] * d0 - J10[:, :, None] * d1) / det[:, :, None]
    gz = (J00[:, :, None] * d1 - J01[:, :, None] * d0) / det[:, :, None]
    h = phi.T[None, :, :] / r[:, :, None]
    return gr, gz, h, 2.0 * np.pi * r * np.abs(det) * w


def lame_element_parts(gr: np.ndarray, gz: np.ndarray, h: np.ndarray, W: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    r"""``(K_lambda, K_mu)``: the element matrices (nel, 2 nb, 2 nb) of :data:`LAME_MATRICES`, local dof
    ``2 a + c`` (scikit-fem's ``ElementVector`` order), from the scalar operators of :func:`scalar_operators`.

    The strain of ``u_r`` at node a is ``(gr_a, 0, h_a, gz_a)``, of ``u_z`` ``(0, gz_a, 0, gr_a)``, so every
    entry of ``W B^T D B`` is a sum of the nine scalar products :math:`G_{XY} = \sum_q W X_a Y_b`
    (X, Y in gr, gz, h), all formed by one product per element: ``D_mu = diag(2, 2, 2, 1)`` gives
    ``2 G_rr + 2 G_hh + G_zz`` (r r), ``G_zr`` (r z), ``G_rz`` (z r), ``2 G_zz + G_rr`` (z z), and
    ``D_lambda`` (ones on the normal strains) the products of the divergences ``gr + h`` and ``gz``.
    The same integrals as :func:`element_stiffness` of :func:`strain_operators`, to round-off
    (tests/test_speed.py), at a tenth of its arithmetic.
    """
    nel, _, nb = gr.shape
    S = np.concatenate([gr, gz, h], axis=2)  # (nel, nqp, 3 nb)
    G = np.matmul((S * W[:, :, None]).transpose(0, 2, 1), S)
    r_, z_, h_ = slice(0, nb), slice(nb, 2 * nb), slice(2 * nb, 3 * nb)
    Grr, Gzz, Ghh = G[:, r_, r_], G[:, z_, z_], G[:, h_, h_]
    Grz, Gzr, Grh, Ghr, Gzh, Ghz = G[:, r_, z_], G[:, z_, r_], G[:, r_, h_], G[:, h_, r_], G[:, z_, h_], G[:, h_, z_]
    K_lam = np.empty((nel, nb, 2, nb, 2))
    K_lam[:, :, 0, :, 0] = Grr + Grh + Ghr + Ghh
    K_lam[:, :, 0, :, 1] = Grz + Ghz
    K_lam[:, :, 1, :, 0] = Gzr + Gzh
    K_lam[:, :, 1, :, 1] = Gzz
    K_mu = np.empty((nel, nb, 2, nb, 2))
    K_mu[:, :, 0, :, 0] = 2.0 * (Grr + Ghh) + Gzz
    K_mu[:, :, 0, :, 1] = Gzr
    K_mu[:, :, 1, :, 0] = Grz
    K_mu[:, :, 1, :, 1] = 2.0 * Gzz + Grr
    return K_lam.reshape(nel, 2 * nb, 2 * nb), K_mu.reshape(nel, 2 * nb, 2 * nb)
