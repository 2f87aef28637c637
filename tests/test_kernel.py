"""The 2D meshers' CAD kernels: gmsh's built-in one (the default) and OpenCASCADE build the same meridian.

The kernel only builds the lines and arcs that gmsh then meshes with the same
size law, so both must give the same named groups, the same curved boundaries
(the arcs' nodes on the sphere) and the same areas, and forces that agree
within their estimated errors.  At the lambda = 1 cusp, where a curved
element's Jacobian can vanish at a vertex whichever kernel placed the nodes,
such an element is made straight-sided (:func:`mesh2d.straighten_degenerate`).
"""

import math

import numpy as np
import pytest

from bondcontact.case import BondedPair, ParameterError
from bondcontact.fem import axisymmetric as ax
from bondcontact.fem import mesh2d, mesh2d_pair
from bondcontact.fem.mesher import MeshError, check_jacobians, min_jacobians


def _area(mesh, name: str, Rp: float) -> float:
    from skfem import Basis, ElementTriP2, Functional

    basis = Basis(mesh, ElementTriP2(), intorder=4, elements=mesh.subdomains[name])
    return Functional(lambda w: 1.0 + 0 * w.x[0]).assemble(basis) / Rp**2


@pytest.mark.parametrize("lam", [0.6, 1.0])  # a bond with a free sphere surface beside it, and the cusp
@pytest.mark.parametrize("kernel", mesh2d.KERNELS)
def test_each_kernel_meshes_the_meridian_of_the_closed_form(kernel, lam):
    # Areas in units of Rp^2: the sphere's meridian is a quarter disc (pi/4); the bond's is
    # int_0^lam (zc - sqrt(1 - r^2)) dr = zc lam - (lam sqrt(1 - lam^2) + asin lam)/2.  P2 elements
    # interpolate the arcs quadratically: measured 1.6e-6 (sphere) and 2.3e-6 (bond, lam = 1) at mesh
    # scale 1 with either kernel; 1e-5 allows 4x that, while an arc meshed as its chord or about a wrong
    # centre errs by more than 1e-3.
    case = BondedPair(lam, 2.0)
    zc = 1.0 + 0.5 * case.gap_ratio
    bond = zc * lam - 0.5 * (lam * math.sqrt(1.0 - lam * lam) + math.asin(lam))
    half = mesh2d.mesh_half_model(case, 1.0, kernel=kernel).mesh
    names = {"axis", "bond_free", "interface", "loaded", "midplane"} | ({"free"} if lam < 1 else set())
    assert set(half.boundaries) == names and set(half.subdomains) == {"sphere", "bond"}
    assert _area(half, "bond", case.Rp) == pytest.approx(bond, rel=1e-5)
    assert _area(half, "sphere", case.Rp) == pytest.approx(math.pi / 4, rel=1e-5)
    # every node of the interface (vertices and mid-edge nodes) on the sphere, to round-off
    p = half.doflocs / case.Rp
    nodes = np.unique(half.facets[:, half.boundaries["interface"]])
    assert np.abs(np.hypot(p[0, nodes], p[1, nodes] - zc) - 1.0).max() < 1e-12
    full = mesh2d_pair.mesh_pair_model(case, 1.0, kernel=kernel).mesh
    assert set(full.subdomains) == {"sphere_i", "sphere_j", "bond"}
    assert _area(full, "bond", case.Rp) == pytest.approx(2 * bond, rel=1e-5)
    for sphere in ("sphere_i", "sphere_j"):
        assert _area(full, sphere, case.Rp) == pytest.approx(math.pi / 4, rel=1e-5)


def test_a_fillet_meshes_with_either_kernel():
    # The geo kernel keeps the fillet arc's centre as a model point; it must not become a mesh node (the
    # half model's nodes all lie in r >= 0, z >= 0 inside the sphere's bounding box; the centre is outside).
    case = BondedPair(0.6, 2.0)
    centre, _, _ = mesh2d.fillet_points(case, 0.05)
    for kernel in mesh2d.KERNELS:
        m = mesh2d.mesh_half_model(case, 1.0, fillet_ratio=0.05, kernel=kernel).mesh
        p = m.doflocs / case.Rp
        assert np.min(np.hypot(p[0] - centre[0], p[1] - centre[1])) > 0.05 * (1 - 1e-9)  # none inside the arc
        assert set(m.boundaries) == {"axis", "bond_free", "free", "interface", "loaded", "midplane"}


@pytest.mark.parametrize("lam", [0.6, 1.0])
def test_the_kernels_forces_agree_within_their_estimates(lam):
    # The meshes differ (nodes placed by each kernel's curve parametrisation), so the forces at rtol 1e-3
    # may differ by the discretisation error: by no more than the sum of the two estimated errors (the
    # criterion of benchmarks/compare_forces.py; measured 0.03 and 0.015 of that sum).
    forces = {}
    before = mesh2d.KERNEL
    try:
        for kernel in mesh2d.KERNELS:
            mesh2d.KERNEL = kernel
            ax.LEVELS.clear()
            forces[kernel] = ax.solve(BondedPair(lam, 2.0), rtol=1e-3)
    finally:
        mesh2d.KERNEL = before
        ax.LEVELS.clear()
    geo, occ = forces["geo"], forces["occ"]
    assert abs(geo.normal_force_N / occ.normal_force_N - 1) <= geo.estimated_rel_error + occ.estimated_rel_error


def test_a_kernel_outside_the_choices_is_refused():
    with pytest.raises(ParameterError, match=r"kernel must be one of geo, occ, got 'built-in'"):
        mesh2d.mesh_half_model(BondedPair(0.6, 2.0), 1.0, kernel="built-in")
    with pytest.raises(ParameterError, match="kernel must be one of"):
        mesh2d_pair.mesh_pair_model(BondedPair(0.6, 2.0), 1.0, kernel="OCC")


def test_an_element_whose_jacobian_vanishes_at_a_vertex_is_made_straight():
    # Two 6-node triangles; the first's mid-edge node on (0,0)-(1,0) sits at (0.25, 0.25), so its edge leaves
    # (0,0) along (4 m - 3 v0 - v1) = (0, 1), parallel to the edge to (0,1): the Jacobian there is exactly 0
    # (the cusp's degenerate vertex in miniature). Made affine, each triangle's Jacobian is twice its area, 1.
    from skfem import MeshTri2

    p = np.array([[0, 1, 0, 1, 0.25, 0.5, 0.0, 1.0, 0.5], [0, 0, 1, 1, 0.25, 0.5, 0.5, 0.5, 1.0]], dtype=float)
    t = np.array([[0, 1, 2, 4, 5, 6], [1, 3, 2, 7, 8, 5]]).T
    mesh = MeshTri2(p, t, sort_t=False)
    worst = min_jacobians(mesh, 5)  # returned, not raised (scikit-fem's detDF raises on an exact zero)
    assert worst[0] == 0.0 and worst[1] == pytest.approx(1.0, rel=1e-12)
    with pytest.raises(MeshError, match="1 of 2 elements"):
        check_jacobians(mesh, 5)
    fixed, count = mesh2d.straighten_degenerate(mesh)
    assert count == 1
    np.testing.assert_allclose(min_jacobians(fixed, 5), [1.0, 1.0], rtol=1e-12)
    # only the bent edge's mid-node moved (the first element's other two already sat on their chords)
    moved = np.flatnonzero(np.any(fixed.doflocs != mesh.doflocs, axis=0))
    assert len(moved) == 1 and fixed.doflocs[:, moved[0]].tolist() == [0.5, 0.0]
    same, none = mesh2d.straighten_degenerate(fixed)
    assert none == 0 and same is fixed


@pytest.mark.slow  # an 80k-element mesh: about 5 s
def test_the_cusp_mesh_that_had_a_zero_jacobian_is_accepted():
    # Rb/Rp = 1, Lc/Rp = 0.5 at mesh scale 0.03125 (the extremes panel's "Rb/Rp=1 Lc/Rp=0.5 Ep/Eb=1e-3" reaches
    # it): the built-in kernel's mesh had an element with a Jacobian of exactly 0 at the cusp vertex, which
    # gmsh's quality (min scaled Jacobian 9e-9) did not flag and the solver's check refused.  Since the mid-edge
    # nodes are placed by mesher.to_skfem_p2 (on the arcs exactly, where gmsh's setOrder(2) stopped its Newton
    # iteration ~1e-10 short) that element's Jacobian is positive there; the cusp's fix is needed at Lc/Rp = 0.001
    # with the loaded section's grading at mesh scale 0.125, and both meshes are accepted.
    from bondcontact.fem import axisymmetric as ax

    am = mesh2d.mesh_half_model(BondedPair(1.0, 1e-3, gap_ratio=0.5), 0.03125, kernel="geo")
    assert ax.assemble(am.mesh, {"sphere": 0.25, "bond": 0.25}).min_jacobian > 0
    am = mesh2d.mesh_half_model(BondedPair(1.0, 1e-3, gap_ratio=0.001), 0.125, kernel="geo", grade_loaded_edge=True)
    assert am.counts["cusp_straightened"] >= 1
    assert ax.assemble(am.mesh, {"sphere": 0.25, "bond": 0.25}).min_jacobian > 0


def test_the_level_cache_keeps_the_kernels_apart():
    # A level cached under one kernel must not be returned for the other (their meshes differ): each cached
    # solve equals an uncached one with its own kernel, bit for bit, and the two kernels' values differ.
    case, before = BondedPair(0.6, 2.0), mesh2d.KERNEL
    values = {}
    try:
        ax.LEVELS.clear()
        for kernel in mesh2d.KERNELS:
            mesh2d.KERNEL = kernel
            values[kernel] = ax.solve_level(case, 1.0).value
            assert values[kernel] == ax.solve_level(case, 1.0, cache=None).value
    finally:
        mesh2d.KERNEL = before
        ax.LEVELS.clear()
    assert values["geo"] != values["occ"]
