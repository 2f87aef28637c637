"""What the 2D and 3D meshers share: the gmsh session, facet matching and the Jacobian check.

Every mesh of the project is made inside :func:`gmsh_session`: one gmsh session
per process, a fresh model per mesh, and the same options for both meshers
(one thread, a fixed seed and random factor, no terminal output), so the same
arguments give the same mesh in 2D and 3D alike, whatever was meshed before.
:func:`match_facets` finds gmsh's boundary elements among a scikit-fem mesh's
facets; :func:`check_jacobians` refuses an element whose isoparametric
Jacobian is not positive at its nodes or quadrature points.  Every failure of
meshing is a :class:`MeshError`.
"""

from __future__ import annotations

from contextlib import contextmanager
from functools import lru_cache

import numpy as np

__all__ = ["MeshError", "GMSH_OPTIONS", "gmsh_session", "match_facets", "with_names", "triangle_facets", "to_skfem",
           "to_skfem_p2",
           "intorder", "reference_rule", "min_jacobians",
           "check_jacobians"]


class MeshError(RuntimeError):
    """gmsh failed, or a mesh has an element with a non-positive Jacobian, or boundaries do not match facets."""


#: Options set for every mesh, 2D and 3D: one thread and a fixed seed make meshing deterministic.
GMSH_OPTIONS = {
    "General.Terminal": 0,
    "General.NumThreads": 1,
    "Mesh.MaxNumThreads1D": 1,
    "Mesh.MaxNumThreads2D": 1,
    "Mesh.MaxNumThreads3D": 1,
    "Mesh.RandomSeed": 1,
    "Mesh.RandomFactor": 1e-9,
}


@contextmanager
def gmsh_session(name: str = "bondcontact"):
    """A new, empty gmsh model in the process's one gmsh session, with :data:`GMSH_OPTIONS` set; removed on exit.

    gmsh is initialised on first use and stays initialised for the life of the
    process (starting it, OpenCASCADE included, costs about 0.2 s once).  gmsh's
    options are global, not per model, so every model starts from gmsh's
    defaults plus :data:`GMSH_OPTIONS`: what one mesher sets never leaks into
    the next mesh, and a mesh depends only on its own arguments.  Not reentrant.
    """
    import gmsh

    if not gmsh.isInitialized():
        gmsh.initialize(readConfigFiles=False, interruptible=False)
    gmsh.option.restoreDefaults()
    for key, value in GMSH_OPTIONS.items():
        gmsh.option.setNumber(key, value)
    gmsh.model.add(name)
    try:
        yield gmsh
    finally:
        gmsh.model.remove()


def match_facets(facets: np.ndarray, nodes: np.ndarray, nvertices: int) -> np.ndarray:
    """Indices into ``facets`` (k, nf) of the facets whose vertices are the columns of ``nodes`` (k, m).

    Vertex order within a facet does not matter.  Raises :class:`MeshError` if
    any column of ``nodes`` is not a facet.
    """
    k = facets.shape[0]
    nv = np.int64(nvertices)
    if float(nvertices) ** k >= 2.0**63:
        raise MeshError(f"too many vertices ({nvertices}) for {k}-vertex facet keys")

    def key(f):
        f = np.sort(np.asarray(f, dtype=np.int64), axis=0)
        out = f[0]
        for row in f[1:]:
            out = out * nv + row
        return out

    kf = key(facets)
    order = np.argsort(kf)
    kn = key(nodes)
    pos = np.minimum(np.searchsorted(kf, kn, sorter=order), kf.size - 1)
    found = order[pos]
    if not np.array_equal(kf[found], kn):
        raise MeshError(f"{int(np.count_nonzero(kf[found] != kn))} boundary element(s) do not match the mesh's facets")
    return found


#: What scikit-fem builds lazily from a mesh's elements alone and keeps on the mesh: its facets, their elements and
#: the dofs of its own element (which its isoparametric mapping reads).  ``with_boundaries`` and
#: ``with_subdomains`` copy a mesh by ``dataclasses.replace``, which carries none of it, so the named copy built
#: the facets and the dofs a second time: 4.3 ms of a 2D level of 1.2k elements (cProfile, one case: 2 of 14 ms).
TOPOLOGY_CACHES = ("_facets", "_t2f", "_f2t", "_dofs")


def with_names(mesh, boundaries: dict | None = None, subdomains: dict | None = None):
    """``mesh`` with named ``boundaries`` and ``subdomains`` (scikit-fem's ``with_boundaries``, ``with_subdomains``),
    keeping the :data:`TOPOLOGY_CACHES` that ``mesh`` has built: the copy has the same element and node arrays
    (checked), so the same facets and dofs (``tests/test_mesh_topology.py``)."""
    out = mesh
    if boundaries is not None:
        out = out.with_boundaries(boundaries)
    if subdomains is not None:
        out = out.with_subdomains(subdomains)
    if out is not mesh and out.t is mesh.t and out.doflocs is mesh.doflocs and out.elem is mesh.elem:
        built = vars(mesh)
        for name in TOPOLOGY_CACHES:
            if name in built and name not in vars(out):
                setattr(out, name, built[name])
    return out


def triangle_facets(t: np.ndarray, nvertices: int) -> tuple[np.ndarray, np.ndarray]:
    """``(facets, t2f)`` of the triangles ``t`` (3, nel): scikit-fem's ``Mesh.build_entities`` for its triangle's
    edges (0 1, 1 2, 0 2), the same arrays, each edge's sorted vertex pair found as one integer key instead of
    as a column of a 2-row array (``np.unique(axis=1)``: 3.4 against 0.4 ms at 1.2k triangles;
    ``tests/test_mesh_topology.py``)."""
    indexing = np.hstack([t[[0, 1]], t[[1, 2]], t[[0, 2]]])
    ends = np.sort(indexing, axis=0)
    nv = np.int64(nvertices)
    keys, t2f = np.unique(ends[0].astype(np.int64) * nv + ends[1], return_inverse=True)
    facets = np.ascontiguousarray(np.vstack([keys // nv, keys % nv]).astype(t.dtype))
    return facets, t2f.reshape(3, t.shape[1])


def intorder(element_order: int) -> int:
    """The 2D models' quadrature degree: 2p + 1 integrates the 1/r-weighted hoop term of degree-p elements.

    Here because the 2D meshers check their cusp elements at the same points as the solvers
    (:func:`bondcontact.fem.mesh2d.straighten_degenerate`); :mod:`bondcontact.fem.axisymmetric` re-exports it.
    """
    return 2 * element_order + 1


@lru_cache(maxsize=64)
def reference_rule(element_type: type, intorder: int, at_nodes: bool = False) -> tuple:
    """``(X, w, phi, dphi)`` of ``element_type``'s reference element: scikit-fem's quadrature points and weights
    of degree ``intorder`` (with the element's nodes before them if ``at_nodes``), and each basis function's
    value and gradient there, (nb, n) and (nb, 2, n).  Kept per element type and degree (read-only): scikit-fem
    builds a rule from its tables at every call, 0.2 ms of a 2D level's assembly each time (and its basis
    functions 12 calls more); the same arrays."""
    from skfem.quadrature import get_quadrature

    element = element_type()
    X, w = get_quadrature(element.refdom, intorder)
    if at_nodes:
        X = np.hstack([element.doflocs.T, X])
    ref = [element.lbasis(X, i) for i in range(element.doflocs.shape[0])]
    out = (X, w, np.array([b[0] for b in ref]), np.array([b[1] for b in ref]))
    for a in out:
        a.setflags(write=False)
    return out


def min_jacobians(mesh, intorder: int, elements=None) -> np.ndarray:
    """Least Jacobian determinant of each element (of ``elements``, default all) over its nodes and quadrature points."""
    from skfem.mapping import MappingAffine, MappingIsoparametric

    pts, _, _, dphi = reference_rule(mesh.elem, intorder, True)
    if not mesh.affine and mesh.dim() == 2:
        return _min_jacobians_isoparametric(mesh, dphi, elements)
    # a fresh mapping, built as Mesh.mapping() builds it (that one is cached on the mesh, and moved nodes would
    # be checked with their old Jacobians)
    mapping = MappingAffine(mesh) if mesh.affine else MappingIsoparametric(mesh, mesh.elem(), mesh.bndelem)
    dim = mesh.dim()
    with np.errstate(all="ignore"):
        if mesh.affine:  # the same Jacobian at every point of an element
            A = mapping.A if elements is None else mapping.A[:, :, elements]
            J = [[np.repeat(A[i, j][:, None], pts.shape[1], axis=1) for j in range(dim)] for i in range(dim)]
        else:
            J = [[np.atleast_2d(mapping.J(i, j, pts, tind=elements)) for j in range(dim)] for i in range(dim)]
    # the determinant as scikit-fem's detDF forms it, which raises on an exact zero instead of returning it
    if dim == 2:
        det = J[0][0] * J[1][1] - J[0][1] * J[1][0]
    else:
        det = (J[0][0] * (J[1][1] * J[2][2] - J[1][2] * J[2][1]) - J[0][1] * (J[1][0] * J[2][2] - J[1][2] * J[2][0])
               + J[0][2] * (J[1][0] * J[2][1] - J[1][1] * J[2][0]))
    return det.min(axis=1)


def _min_jacobians_isoparametric(mesh, dphi: np.ndarray, elements=None) -> np.ndarray:
    """:func:`min_jacobians` of a curved 2D mesh, bit for bit: the Jacobian summed node by node as scikit-fem's
    ``MappingIsoparametric._J`` sums it (the same products added in the same order), with the reference
    gradients ``dphi`` (nb, 2, points: :func:`reference_rule`'s) evaluated once instead of once per component and
    call (scikit-fem's check was 4-5 ms of a case's 0.12 s, most of it re-evaluating them)."""
    t = mesh.dofs.element_dofs
    if elements is not None:
        t = t[:, elements]
    J = [[np.zeros((t.shape[1], dphi.shape[2])) for _ in range(2)] for _ in range(2)]
    for i in range(2):
        p = mesh.doflocs[i]
        for itr in range(t.shape[0]):
            node = p[t[itr]][:, None]
            for j in range(2):
                J[i][j] += node * dphi[itr][j]
    with np.errstate(all="ignore"):
        det = J[0][0] * J[1][1] - J[0][1] * J[1][0]
    return det.min(axis=1)


def check_jacobians(mesh, intorder: int, elements=None, label: str = "mesh") -> float:
    """Return the least Jacobian determinant; raise :class:`MeshError` if any is not positive.

    An inverted or degenerate element is never used silently (scikit-fem
    itself integrates with ``|det J|``).
    """
    worst = min_jacobians(mesh, intorder, elements)
    bad = np.flatnonzero(~(worst > 0))
    if bad.size:
        raise MeshError(
            f"{bad.size} of {worst.size} elements of the {label} have a non-positive Jacobian determinant "
            f"(least {np.nanmin(worst):.3e})"
        )
    return float(worst.min())


def to_skfem(gmsh, groups, order, scale, quality: float | None = None, elements: dict | None = None):
    """``(mesh, quality)``: a scikit-fem mesh from gmsh's arrays, with vertices numbered first, and the least
    scaled Jacobian of its triangles (gmsh's ``minSJ``; ``quality`` if it was measured already).  ``elements``:
    surface tag -> ``(tags, nodes)`` of its triangles where they were fetched already."""
    from skfem import MeshTri1, MeshTri2

    tri_type = 2 if order == 1 else 9  # 3-node / 6-node triangle
    line_type = 1 if order == 1 else 8
    node_tags, coords, _ = gmsh.model.mesh.getNodes()
    # coordinates by node tag: gmsh's tags need not come sorted (the geo kernel numbers the node of a point
    # that bounds no curve, such as a fillet arc's centre, last)
    xy_of = np.zeros((int(node_tags.max()) + 1, 2))
    xy_of[node_tags.astype(np.int64)] = coords.reshape(-1, 3)[:, :2]
    index_of = np.zeros(len(xy_of), dtype=np.int64)

    cells, subdomain_of, elem_tags = [], [], []
    for (dim, name), tags in groups.items():
        if dim != 2:
            continue
        for tag in tags:
            etags, enodes = (elements[tag] if elements and tag in elements
                             else gmsh.model.mesh.getElementsByType(tri_type, tag))
            cells.append(enodes.reshape(-1, 3 * order).astype(np.int64))
            subdomain_of.append(np.full(len(etags), name, dtype=object))
            elem_tags.append(etags)
    cells = np.vstack(cells)
    names = np.concatenate(subdomain_of)
    if quality is None:
        quality = float(np.min(gmsh.model.mesh.getElementQualities(np.concatenate(elem_tags), "minSJ")))

    # the tags of the vertices, then of the other nodes, each ascending (np.unique's order, by a mask)
    is_vertex, used = np.zeros(len(xy_of), dtype=bool), np.zeros(len(xy_of), dtype=bool)
    is_vertex[cells[:, :3]] = True
    used[cells] = True
    vertex_tags = np.flatnonzero(is_vertex)
    ordered = np.concatenate([vertex_tags, np.flatnonzero(used & ~is_vertex)])
    index_of[ordered] = np.arange(len(ordered))
    p = (xy_of[ordered] * scale).T
    t = index_of[cells].T
    nv = len(vertex_tags)
    t3 = np.ascontiguousarray(t[:3], dtype=np.int32)
    facets, t2f = triangle_facets(t3, nv)
    if order == 2:
        # what scikit-fem's MeshTri2 does to 6-node input (its nodes reordered as its P2 dofs: the vertices, then
        # one per facet, each facet's mid-edge node, gmsh's and scikit-fem's edges in the same order), on the
        # facets built here (its own build sorted the edges' columns, 3.4 ms of a 1.2k-element level)
        if int(t.max()) + 1 != nv + facets.shape[1]:
            raise MeshError(f"{int(t.max()) + 1 - nv} mid-edge nodes for {facets.shape[1]} edges: not a conforming mesh")
        doflocs = np.zeros((2, nv + facets.shape[1]))
        doflocs[:, :nv] = p[:, :nv]
        doflocs[:, (nv + t2f).flatten("F")] = p[:, t[3:].flatten("F")]
        p = doflocs
    cls = MeshTri1 if order == 1 else MeshTri2
    # sort_t=False: MeshTri1 would otherwise sort each element's vertices and lose the orientation
    mesh = cls(np.ascontiguousarray(p), t3, sort_t=False)
    mesh._facets, mesh._t2f = facets, t2f
    if order == 2 and not np.array_equal(mesh.dofs.element_dofs[3:], nv + t2f):
        raise MeshError("scikit-fem numbers the P2 dofs otherwise than vertices, then one per facet")

    ends_of = {}
    for (dim, name), tags in groups.items():
        if dim == 1:
            lines = [gmsh.model.mesh.getElementsByType(line_type, tag)[1] for tag in tags]
            ends_of[name] = np.hstack([index_of[ln.reshape(-1, 1 + order)[:, :2].astype(np.int64)].T for ln in lines])
    # every boundary's facets in one search (the facets' keys sorted once); a boundary that does not match is
    # named by searching them one by one
    try:
        found = match_facets(mesh.facets, np.hstack(list(ends_of.values())), len(vertex_tags))
    except MeshError:
        for name, ends in ends_of.items():
            try:
                match_facets(mesh.facets, ends, len(vertex_tags))
            except MeshError as exc:
                raise MeshError(f"boundary '{name}': {exc}") from None
        raise
    splits = np.cumsum([ends.shape[1] for ends in ends_of.values()])[:-1]
    boundaries = {name: np.sort(part).astype(np.int32) for name, part in zip(ends_of, np.split(found, splits))}
    subdomains = {name: np.flatnonzero(names == name).astype(np.int32) for dim, name in groups if dim == 2}
    mesh = with_names(mesh, boundaries, subdomains)
    return mesh, quality


def to_skfem_p2(gmsh, groups, arcs: dict, scale: float, passes: int = 3):
    """``(mesh, quality, straightened)``: the 6-node scikit-fem mesh of gmsh's first-order mesh, its mid-edge nodes
    placed here as gmsh's ``setOrder(2)`` places them, the least scaled Jacobian (gmsh's ``minSJ``) of its
    triangles, and how many triangles were made straight-sided (:func:`bondcontact.fem.mesh2d.straighten_inverted`'s
    rule; ``quality`` None if ``passes`` did not make every one positive).

    ``arcs``: curve tag -> ``(cx, cy, radius)`` of each circle arc of the geometry; every other curve and every
    interior edge is straight.  A mid-edge node is the edge's midpoint, and on an arc the point of the arc
    halfway in angle between the edge's ends (gmsh's parametric midpoint), to round-off what gmsh places: gmsh's
    ``setOrder(2)`` was 3.9 of a 5.1k-dof level's 26 ms of meshing, and this is 0.5.  The qualities are gmsh's:
    the curved triangles (an edge on an arc) are given to gmsh (their nodes and 6-node elements, added beside the
    first-order ones) and measured there, a straight-sided one's scaled Jacobian being 1 (gmsh's, of its
    straight triangle's Jacobian, to round-off: 1 - 8.5e-14 at worst on 200 random triangles), and a triangle
    with a non-positive one gets its mid-edge nodes on its chords' midpoints (and so its neighbours on those
    edges), at most ``passes`` times, as before.
    """
    from skfem import MeshTri2

    node_tags, coords, _ = gmsh.model.mesh.getNodes()
    xy_of = np.zeros((int(node_tags.max()) + 1, 2))
    xy_of[node_tags.astype(np.int64)] = coords.reshape(-1, 3)[:, :2]
    surfaces, cells, subdomain_of, start = [], [], [], 0  # surfaces: (tag, its first triangle, its count)
    for (dim, name), tags in groups.items():
        if dim != 2:
            continue
        for tag in tags:
            _, enodes = gmsh.model.mesh.getElementsByType(2, tag)
            surfaces.append((tag, start, enodes.size // 3))
            start += enodes.size // 3
            cells.append(enodes.reshape(-1, 3).astype(np.int64))
            subdomain_of.append(np.full(enodes.size // 3, name, dtype=object))
    cells = np.vstack(cells)
    names = np.concatenate(subdomain_of)
    # the vertices by ascending tag (to_skfem's order), the mid-edge nodes after them, one per facet
    is_vertex = np.zeros(len(xy_of), dtype=bool)
    is_vertex[cells] = True
    vertex_tags = np.flatnonzero(is_vertex)
    index_of = np.zeros(len(xy_of), dtype=np.int64)
    index_of[vertex_tags] = np.arange(vertex_tags.size)
    p = xy_of[vertex_tags]
    nv = vertex_tags.size
    t3 = np.ascontiguousarray(index_of[cells].T, dtype=np.int32)
    facets, t2f = triangle_facets(t3, nv)
    mid = 0.5 * (p[facets[0]] + p[facets[1]])
    lines = {tag: gmsh.model.mesh.getElementsByType(1, tag)[1] for (dim, _), tags in groups.items() if dim == 1
             for tag in tags}
    on_curve = dict(zip(lines, np.split(match_facets(facets, np.hstack(
        [index_of[ln.reshape(-1, 2).astype(np.int64)].T for ln in lines.values()]), nv),
        np.cumsum([ln.size // 2 for ln in lines.values()])[:-1])))
    for tag, (cx, cy, radius) in arcs.items():
        f = on_curve[tag]
        d = (p[facets[0, f]] - (cx, cy)) + (p[facets[1, f]] - (cx, cy))
        mid[f] = (cx, cy) + radius * d / np.hypot(d[:, 0], d[:, 1])[:, None]
    # gmsh measures the curved 6-node triangles (an edge on an arc), added to its model with their mid-edge
    # nodes; a straight-sided one has gmsh's scaled Jacobian 1 (its Jacobian is its straight triangle's)
    on_arc = np.zeros(facets.shape[1], dtype=bool)
    for tag in arcs:
        on_arc[on_curve[tag]] = True
    curved = np.flatnonzero(on_arc[t2f].any(axis=0))
    edges_of = t2f[:, curved]
    used = np.unique(edges_of)
    mid_tags = np.zeros(facets.shape[1], dtype=np.int64)
    mid_tags[used] = int(node_tags.max()) + 1 + np.arange(used.size)
    gmsh.model.mesh.addNodes(2, surfaces[0][0], mid_tags[used],
                             np.column_stack([mid[used], np.zeros(used.size)]).ravel())
    elem_tags = gmsh.model.mesh.getMaxElementTag() + 1 + np.arange(curved.size)
    gmsh.model.mesh.addElementsByType(surfaces[0][0], 9, elem_tags,
                                      np.column_stack([cells[curved], mid_tags[edges_of].T]).ravel())
    straightened, quality = 0, None
    for _ in range(passes):
        minsj = np.asarray(gmsh.model.mesh.getElementQualities(elem_tags, "minSJ"))
        bad = np.flatnonzero(minsj <= 0.0)
        if not bad.size:
            quality = float(minsj.min(initial=1.0))
            break
        edges = np.unique(edges_of[:, bad])
        mid[edges] = 0.5 * (p[facets[0, edges]] + p[facets[1, edges]])
        for f in edges:
            gmsh.model.mesh.setNode(int(mid_tags[f]), [float(mid[f, 0]), float(mid[f, 1]), 0.0], [])
        straightened += bad.size
    else:  # still some after the last pass: their least quality, which the mesher refuses
        quality = float(np.min(gmsh.model.mesh.getElementQualities(elem_tags, "minSJ")))
    doflocs = np.ascontiguousarray(np.vstack([p, mid]).T * scale)
    mesh = MeshTri2(doflocs, t3, sort_t=False)
    mesh._facets, mesh._t2f = facets, t2f
    if not np.array_equal(mesh.dofs.element_dofs[3:], nv + t2f):
        raise MeshError("scikit-fem numbers the P2 dofs otherwise than vertices, then one per facet")
    boundaries = {}
    for (dim, name), tags in groups.items():
        if dim == 1:
            boundaries[name] = np.sort(np.concatenate([on_curve[tag] for tag in tags])).astype(np.int32)
    subdomains = {name: np.flatnonzero(names == name).astype(np.int32) for dim, name in groups if dim == 2}
    return with_names(mesh, boundaries, subdomains), quality, straightened
