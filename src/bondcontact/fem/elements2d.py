r"""The axisymmetric models' element matrices on scikit-fem's scalar basis, and a basis that is only its dof
numbering until fields are asked for (:func:`bondcontact.fem.axisymmetric.assemble` uses both; the Fourier loads
keep the vector basis' strains, ``axisymmetric.strain_operators``).
"""

from __future__ import annotations

import numpy as np

from .mesher import intorder, reference_rule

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

    def component_dofs(self, boundary: str, component: int) -> np.ndarray:
        """``get_dofs(boundary).all(f"u^{component + 1}")``, sorted, read off the numbering instead: component c
        of vertex v is dof ``k v + c`` and of facet f ``k (nv + f) + c`` (k components; tests/test_speed.py
        checks the two agree).  scikit-fem's views, three boundaries of a level, were 0.3 ms of it."""
        nodal, facet = self.dofs.nodal_dofs, self.dofs.facet_dofs
        facets = np.asarray(self.mesh.boundaries[boundary])
        vertices = np.unique(self.mesh.facets[:, facets])
        parts = [nodal[component][vertices]]
        if facet.size:
            parts.append(facet[component][facets])
        return np.concatenate(parts)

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
    _, w, phi, dphi = reference_rule(mesh.elem, q)  # (ng, nqp), (ng, 2, nqp): the geometry's basis
    gdofs = mesh.dofs.element_dofs  # (ng, nel): the geometry's nodes of each element
    xr, xz = mesh.doflocs[0][gdofs].T, mesh.doflocs[1][gdofs].T  # (nel, ng)
    J00, J01, J10, J11 = xr @ dphi[:, 0], xr @ dphi[:, 1], xz @ dphi[:, 0], xz @ dphi[:, 1]
    det = J00 * J11 - J01 * J10
    r = xr @ phi
    selem = element(element_order).elem
    if type(selem) is not mesh.elem:  # a solution element other than the geometry's
        _, _, phi, dphi = reference_rule(type(selem), q)
    d0, d1 = dphi[:, 0].T, dphi[:, 1].T  # (nqp, nb)
    gr = (J11[:, :, None] * d0 - J10[:, :, None] * d1) / det[:, :, None]
    gz = (J00[:, :, None] * d1 - J01[:, :, None] * d0) / det[:, :, None]
    h = phi.T[None, :, :] / r[:, :, None]
    return gr, gz, h, 2.0 * np.pi * r * np.abs(det) * w


def lame_element_parts(gr: np.ndarray, gz: np.ndarray, h: np.ndarray, W: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    r"""``(K_lambda, K_mu)``: the element matrices (nel, 2 nb, 2 nb) of :data:`LAME_MATRICES`, local dof
    ``2 a + c`` (scikit-fem's ``ElementVector`` order), from the scalar operators of :func:`scalar_operators`.

    The strain of ``u_r`` at node a is ``(gr_a, 0, h_a, gz_a)``, of ``u_z`` ``(0, gz_a, 0, gr_a)``: stacked over
    the four components and the quadrature points, ``K_mu`` is one product per element, ``B^T (W D_mu) B`` with
    ``D_mu = diag(2, 2, 2, 1)``, and ``K_lambda`` that of the divergences (``gr + h`` of ``u_r``, ``gz`` of
    ``u_z``).  The same integrals as :func:`element_stiffness` of :func:`strain_operators`, to round-off
    (tests/test_speed.py), at a tenth of its arithmetic; built directly in the local order, they cost half of
    the nine scalar products ``sum_q W X_a Y_b`` summed into blocks that they replace (3.9 against 8.2 ms at
    1.2k elements, a loaded machine; the parts within 4.6e-16 of their largest entry).
    """
    nel, nq, nb = gr.shape
    B = np.zeros((nel, 4, nq, nb, 2))  # (component e_rr, e_zz, e_tt, g_rz; point; node a; u_r or u_z)
    B[:, 0, :, :, 0] = gr
    B[:, 1, :, :, 1] = gz
    B[:, 2, :, :, 0] = h
    B[:, 3, :, :, 0] = gz
    B[:, 3, :, :, 1] = gr
    B = B.reshape(nel, 4 * nq, 2 * nb)
    w_mu = (np.array([2.0, 2.0, 2.0, 1.0])[None, :, None] * W[:, None, :]).reshape(nel, 4 * nq)
    K_mu = np.matmul((B * w_mu[:, :, None]).transpose(0, 2, 1), B)
    div = np.empty((nel, nq, nb, 2))
    div[..., 0] = gr + h
    div[..., 1] = gz
    div = div.reshape(nel, nq, 2 * nb)
    K_lam = np.matmul((div * W[:, :, None]).transpose(0, 2, 1), div)
    return K_lam, K_mu
