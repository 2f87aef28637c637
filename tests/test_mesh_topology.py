"""A named mesh keeps the topology its unnamed original built (``mesher.with_names``), and it is its own.

scikit-fem builds a mesh's facets and its element's dofs lazily and keeps them on the mesh; the copies that
``with_boundaries`` / ``with_subdomains`` return do not carry them, so the 2D meshers pass them on.  These
checks hold the passed-on arrays to a fresh build from the named mesh's own elements, and a solve with them
to the same solve without them, bit for bit.
"""

import numpy as np
import pytest

from bondcontact.case import BondedPair
from bondcontact.fem import axisymmetric, mesher
from bondcontact.fem.mesh2d import mesh_half_model
from bondcontact.fem.mesh2d_pair import mesh_pair_model


def _fresh_topology(mesh):
    from skfem.assembly import Dofs

    facets, t2f = mesh.build_entities(mesh.t, mesh.elem.refdom.facets)
    return facets, t2f, mesh.build_inverse(mesh.t, t2f), Dofs(mesh, mesh.elem()).element_dofs


@pytest.mark.parametrize("build", [
    lambda: mesh_half_model(BondedPair(0.6, 2.0), 1.0, 2).mesh,
    lambda: mesh_half_model(BondedPair(1.0, 2.0), 1.0, 2).mesh,
    lambda: mesh_pair_model(BondedPair(0.3, 2.0), 1.0, 2).mesh,
], ids=["half", "half-full-bond", "pair"])
def test_the_named_mesh_has_its_own_facets_and_dofs(build):
    mesh = build()
    assert mesh.boundaries and mesh.subdomains
    passed_on = {name for name in mesher.TOPOLOGY_CACHES if name in vars(mesh)}
    assert {"_facets", "_t2f", "_dofs"} <= passed_on  # built on the unnamed mesh (to match gmsh's boundaries)
    facets, t2f, f2t, element_dofs = _fresh_topology(mesh)
    np.testing.assert_array_equal(mesh.facets, facets)
    np.testing.assert_array_equal(mesh.t2f, t2f)
    np.testing.assert_array_equal(mesh.f2t, f2t)
    np.testing.assert_array_equal(mesh.dofs.element_dofs, element_dofs)


def test_a_copy_with_other_nodes_is_not_given_the_topology():
    from dataclasses import replace

    mesh = mesh_half_model(BondedPair(0.6, 2.0), 1.0, 2).mesh
    moved = replace(mesh, doflocs=mesh.doflocs * 1.5)
    named = mesher.with_names(moved, {"all": np.arange(3)})
    assert named.doflocs is not mesh.doflocs and "_dofs" not in vars(named)


def test_a_solve_is_the_same_with_and_without_the_passed_on_topology(monkeypatch):
    case = BondedPair(0.6, 2.0)
    axisymmetric.LEVELS.clear()
    shared = axisymmetric.solve(case, rtol=1e-2)
    axisymmetric.LEVELS.clear()
    monkeypatch.setattr(mesher, "TOPOLOGY_CACHES", ())
    own = axisymmetric.solve(case, rtol=1e-2)
    axisymmetric.LEVELS.clear()

    def untimed(levels):  # every level record (Level.as_dict) but what it cost
        return [{k: v for k, v in lv.items() if not k.startswith("t_") and k != "peak_rss_mb"} for lv in levels]

    assert untimed(shared.levels) == untimed(own.levels) and len(shared.levels) >= 3
    assert (shared.normal_force_N, shared.estimated_rel_error) == (own.normal_force_N, own.estimated_rel_error)


@pytest.mark.parametrize("lam", [0.6, 1.0])
def test_the_jacobian_check_is_scikit_fems_bit_for_bit(lam):
    # min_jacobians sums a curved mesh's Jacobian node by node itself, as scikit-fem's isoparametric mapping does
    # (the reference gradients evaluated once): the least determinants must be the mapping's exactly, on all
    # elements and on a subset, lambda = 1's cusp (whose determinants at E are near round-off) included.
    from skfem.mapping import MappingIsoparametric
    from skfem.quadrature import get_quadrature

    from bondcontact.fem.mesher import intorder, min_jacobians

    mesh = mesh_half_model(BondedPair(lam, 2.0), 0.25).mesh
    X, _ = get_quadrature(mesh.elem.refdom, intorder(2))
    pts = np.hstack([mesh.elem.doflocs.T, X])
    mapping = MappingIsoparametric(mesh, mesh.elem(), mesh.bndelem)
    for elements in (None, mesh.subdomains["bond"]):
        J = [[np.atleast_2d(mapping.J(i, j, pts, tind=elements)) for j in range(2)] for i in range(2)]
        np.testing.assert_array_equal(min_jacobians(mesh, intorder(2), elements),
                                      (J[0][0] * J[1][1] - J[0][1] * J[1][0]).min(axis=1))


@pytest.mark.parametrize("lam, gap, scale", [(0.6, 0.07, 0.5), (1.0, 0.001, 2.0)], ids=["plain", "straightened"])
def test_the_quality_straightening_measured_is_the_one_to_skfem_measures(monkeypatch, lam, gap, scale):
    # straighten_and_measure hands the least scaled Jacobian it measured to to_skfem, which then does not ask gmsh
    # again; and to_skfem searches every boundary's facets at once.  Forcing the second measurement (as if the
    # straightening's last pass had moved nodes) must give the same mesh and the same quality, here and where
    # triangles were straightened (lambda = 1, Lc/Rp = 0.001 at mesh scale 2: two of them).
    from bondcontact.fem import mesh2d

    case = BondedPair(lam, 2.0, gap_ratio=gap)
    reused = mesh_half_model(case, scale)
    real = mesh2d.straighten_and_measure
    monkeypatch.setattr(mesh2d, "straighten_and_measure", lambda *a, **k: (real(*a, **k)[0], None))
    measured = mesh_half_model(case, scale)
    assert reused.min_scaled_jacobian == measured.min_scaled_jacobian
    assert reused.counts == measured.counts and (gap > 0.01 or reused.counts["straightened"] > 0)
    np.testing.assert_array_equal(reused.mesh.doflocs, measured.mesh.doflocs)
    for name, facets in measured.mesh.boundaries.items():
        np.testing.assert_array_equal(reused.mesh.boundaries[name], facets)


@pytest.mark.parametrize("order", [1, 2])
def test_the_triangle_facets_are_scikit_fems(order):
    # to_skfem builds a mesh's facets itself (mesher.triangle_facets) and hands them to scikit-fem, which would
    # otherwise build them by np.unique(axis=1): the same facets, element-to-facet map and dtypes, and so the
    # same P2 dof numbering (the mid-edge nodes placed by it).
    from skfem.assembly import Dofs

    mesh = mesh_half_model(BondedPair(1.0, 2.0), 0.5, order).mesh
    facets, t2f = mesh.build_entities(mesh.t, mesh.elem.refdom.facets)
    ours = mesher.triangle_facets(mesh.t, mesh.nvertices)
    for a, b in zip(ours, (facets, t2f)):
        np.testing.assert_array_equal(a, b)
        assert a.dtype == b.dtype
    np.testing.assert_array_equal(mesh.dofs.element_dofs, Dofs(mesh, mesh.elem()).element_dofs)
