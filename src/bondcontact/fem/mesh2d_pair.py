r"""Parametric gmsh meshes of the axisymmetric FULL pair: both spheres and the whole bond, no mid-plane symmetry.

Coordinates are :math:`(r, z)` in units of the particle radius :math:`R_i`
(scaled to metres at the end), :math:`z` along the line of centres and
:math:`z = 0` the middle of the gap on the axis.  The lower sphere ``i``
(radius :math:`R_i`) has its centre at :math:`z_i = -(R_i + L_c/2)`, the upper
sphere ``j`` (radius :math:`R_j`) at :math:`z_j = R_j + L_c/2`; of each sphere
the half facing the gap is meshed, down to (up to) its equatorial section, the
loaded section.  The bond is the cylinder :math:`r \le R_b = \lambda \min(R_i,
R_j)` (Eq. 4) between the two sphere surfaces::

    Oj (0, zj) -------------- loaded_j -------------- Ej (Rj, zj)
    |              sphere_j                 free_j  /
    Dj (0, Lc/2) ~~~~~~~~~~ interface_j ~~~~~~~ Cj (Rb, zj - sqrt(Rj^2 - Rb^2))
    |               bond                       | bond_free
    Di (0, -Lc/2) ~~~~~~~~~ interface_i ~~~~~~~ Ci (Rb, zi + sqrt(Ri^2 - Rb^2))
    |              sphere_i                 free_i  \
    Oi (0, zi) -------------- loaded_i -------------- Ei (Ri, zi)

(the axis is the left edge, group ``axis``).  When the bond is as wide as the
smaller sphere (:math:`\lambda = 1`) that sphere's C is its E and the bond ends
there in the zero-angle sliver of the half model (:mod:`bondcontact.fem.mesh2d`).

Named groups (scikit-fem's, as the half model's): surfaces ``sphere_i``, ``sphere_j``, ``bond``; curves
``loaded_i``, ``loaded_j``, ``axis``, ``interface_i``, ``interface_j``,
``bond_free`` and ``free_i``, ``free_j`` (absent at a cusp).

**Element sizes** are the half model's size law (:class:`~bondcontact.fem.mesh2d.MeshSizes`),
applied per sphere: above :math:`z = 0` the law of sphere ``j`` in that
sphere's own frame (radius :math:`R_j`, bond :math:`R_b/R_j`, gap
:math:`L_c/R_j`, scaled by :math:`R_j`), below it the law of sphere ``i``
mirrored.  For an equal pair the size field is therefore exactly the half
model's, mirrored.

:func:`mirror_half_mesh` builds the full pair from a half-model mesh and its
mirror image instead: for an equal pair the two models then share one mesh and
must agree to round-off (tests/test_pair.py).
"""

from __future__ import annotations

import itertools
import math
import time

import numpy as np

from ..case import BondedPair, ParameterError, check
from .mesh2d import (MIN_BOND_RADIUS_RATIO, MIN_GAP_RATIO, AxisymmetricMesh, MeshSizes, cad_kernel, check_kernel,
                     column_edges, layer_rows, set_meshing_options, size_law, straighten_degenerate,
                     straighten_and_measure, to_skfem)
from .mesher import MeshError, gmsh_session, match_facets, with_names
from .sizing import Geometry as _Geometry
from .sizing import set_background

__all__ = ["SURFACES", "check_pair_geometry", "pair_split", "pair_size", "mesh_pair_model", "mirror_half_mesh"]

#: Subdomains of the full-pair mesh, each with its own material.
SURFACES = ("sphere_i", "sphere_j", "bond")


def check_pair_geometry(case: BondedPair) -> None:
    """Refuse, before any mesh, a pair whose geometry either sphere's mesh is not verified on.

    Each sphere is meshed with the half model's size law in its own frame, so
    the half model's limits hold per sphere: Lc/Rk >= MIN_GAP_RATIO and
    Rb/Rk >= MIN_BOND_RADIUS_RATIO for k = i, j (the larger sphere is the
    binding one).  A bond wider than the smaller sphere cannot be asked for:
    lambda = Rb/min(Ri, Rj) is at most 1 (PARAMETERS).
    """
    big = max(1.0, case.partner_radius_ratio)  # the larger radius, in units of Ri
    if case.gap_ratio / big < MIN_GAP_RATIO:
        raise ParameterError(
            f"gap_ratio = {case.gap_ratio:g} with partner_radius_ratio = {case.partner_radius_ratio:g}: the gap "
            f"over the larger sphere's radius is {case.gap_ratio / big:.3g}, the finite-element meshes need "
            f"Lc/max(Ri, Rj) >= {MIN_GAP_RATIO:g}"
        )
    lam_big = case.Rb / (big * case.Ri)
    if lam_big < MIN_BOND_RADIUS_RATIO:
        raise ParameterError(
            f"bond_radius_ratio = {case.bond_radius_ratio:g} with partner_radius_ratio = "
            f"{case.partner_radius_ratio:g}: the bond radius over the larger sphere's radius is {lam_big:.3g}, "
            f"the finite-element meshes need Rb/max(Ri, Rj) >= {MIN_BOND_RADIUS_RATIO:g}"
        )


def pair_split(case: BondedPair, sizes: MeshSizes) -> float:
    """Where the full pair's structured layer ends (units of Ri): the lesser of the two spheres' (0: none).

    Each sphere's :meth:`~bondcontact.fem.sizing.MeshSizes.layer_split` in its
    own frame; the layer is structured only where both call it thin.
    """
    if not isinstance(sizes, MeshSizes):
        return 0.0
    rho, gap, b = case.partner_radius_ratio, case.gap_ratio, case.Rb / case.Ri
    r_i = sizes.layer_split(_Geometry(b, gap))
    r_j = rho * sizes.layer_split(_Geometry(b / rho, gap / rho))
    return max(0.0, min(r_i, r_j))


def pair_size(case: BondedPair, sizes: MeshSizes, s: float, grade_loaded_edge: bool = False,
              layer_split: float = 0.0) -> str:
    """The target element size (units of Ri) as a gmsh formula: each sphere's half-model law in its own frame.

    ``y >= 0`` (sphere j's side of the gap's middle): ``Rj * law_j(x/Rj, y/Rj)``;
    ``y < 0``: ``law_i(x, -y)``.  ``layer_split`` (units of Ri) as in
    :func:`~bondcontact.fem.mesh2d.size_law`.
    """
    rho, gap, b = case.partner_radius_ratio, case.gap_ratio, case.Rb / case.Ri
    inv = repr(1.0 / rho)
    law_j = size_law(sizes, b / rho, gap / rho, s, grade_loaded_edge, r=f"(x*{inv})", z=f"(y*{inv})",
                     layer_split=layer_split / rho)
    law_i = size_law(sizes, b, gap, s, grade_loaded_edge, r="x", z="(-y)", layer_split=layer_split)
    return f"Step(y)*{rho!r}*{law_j} + (1 - Step(y))*{law_i}"


def mesh_pair_model(
    case: BondedPair,
    mesh_scale: float = 1.0,
    element_order: int = 2,
    sizes: MeshSizes = MeshSizes(),
    grade_loaded_edge: bool = False,
    kernel: str | None = None,
) -> AxisymmetricMesh:
    """Mesh the axisymmetric full pair of ``case`` with gmsh (its built-in CAD kernel unless ``kernel="occ"``).

    Deterministic; ``kernel`` as in :func:`~bondcontact.fem.mesh2d.mesh_half_model`.
    Raises :class:`~bondcontact.case.ParameterError` (before any mesh) for a
    geometry outside the meshes' limits, :class:`MeshError` if gmsh fails or an
    element has a non-positive Jacobian.
    """
    check_pair_geometry(case)
    kernel = check_kernel(kernel)
    if element_order not in (1, 2):
        raise ParameterError(f"element_order must be 1 or 2, got {element_order!r}")
    mesh_scale = check("mesh_scale", mesh_scale)
    rho, g = case.partner_radius_ratio, case.gap_ratio
    b = case.Rb / case.Ri
    zi, zj = -(1.0 + 0.5 * g), rho + 0.5 * g
    cusp_i, cusp_j = b >= 1.0, b >= rho  # the bond is as wide as that sphere: C is its equator E
    t0 = time.perf_counter()
    try:
        with gmsh_session("pair_model") as gmsh:
            cad = cad_kernel(gmsh, kernel)
            Oi, Ei, Di = cad.addPoint(0.0, zi, 0.0), cad.addPoint(1.0, zi, 0.0), cad.addPoint(0.0, -0.5 * g, 0.0)
            Oj, Ej, Dj = cad.addPoint(0.0, zj, 0.0), cad.addPoint(rho, zj, 0.0), cad.addPoint(0.0, 0.5 * g, 0.0)
            Ci = Ei if cusp_i else cad.addPoint(b, zi + math.sqrt(1.0 - b * b), 0.0)
            Cj = Ej if cusp_j else cad.addPoint(b, zj - math.sqrt(rho * rho - b * b), 0.0)
            loaded_i, loaded_j = cad.addLine(Oi, Ei), cad.addLine(Ej, Oj)
            free_i = None if cusp_i else cad.addCircleArc(Ei, Oi, Ci)
            free_j = None if cusp_j else cad.addCircleArc(Cj, Oj, Ej)
            # the structured part of a thin bond, 0 <= r <= r1 (mesh2d.mesh_half_model): columns from
            # interface i to interface j, ``rows`` for each sphere's half of the bond
            r1 = pair_split(case, sizes)
            cols_i, cols_j, inner, split = [], [], [], None
            if r1 > 0.0:
                def t_i(r):
                    return 0.5 * g + 1.0 - np.sqrt(1.0 - r * r)

                def t_j(r):
                    return 0.5 * g + rho - np.sqrt(rho * rho - r * r)
                law = pair_size(case, sizes, mesh_scale, grade_loaded_edge, layer_split=r1)
                r_k = column_edges(r1, [(law, lambda r: -t_i(r)), (law, t_j)])
                rows = 2 * layer_rows(sizes, mesh_scale)
                pts_i = [Di] + [cad.addPoint(float(x), float(-t_i(x)), 0.0) for x in r_k[1:]]
                pts_j = [Dj] + [cad.addPoint(float(x), float(t_j(x)), 0.0) for x in r_k[1:]]
                cols_i = [cad.addCircleArc(a, Oi, c) for a, c in itertools.pairwise(pts_i)]
                cols_j = [cad.addCircleArc(a, Oj, c) for a, c in itertools.pairwise(pts_j)]
                Pi, Pj = pts_i[-1], pts_j[-1]
                split = cad.addLine(Pi, Pj)
            interface_i = cad.addCircleArc(Ci, Oi, Pi if split else Di)
            interface_j = cad.addCircleArc(Pj if split else Dj, Oj, Cj)
            bond_free = cad.addLine(Ci, Cj)
            axis_i, axis_bond, axis_j = cad.addLine(Di, Oi), cad.addLine(Dj, Di), cad.addLine(Oj, Dj)
            sphere_i = cad.addPlaneSurface([cad.addCurveLoop(
                [loaded_i] + ([free_i] if free_i else []) + [interface_i, *[-c for c in reversed(cols_i)], axis_i])])
            sphere_j = cad.addPlaneSurface([cad.addCurveLoop(
                [axis_j, *cols_j, interface_j] + ([free_j] if free_j else []) + [loaded_j])])
            if split:
                inner = [cad.addPlaneSurface([cad.addCurveLoop(
                    [*cols_i, split, *[-c for c in reversed(cols_j)], axis_bond])])]
                bond = cad.addPlaneSurface([cad.addCurveLoop([-interface_i, bond_free, -interface_j, -split])])
            else:
                bond = cad.addPlaneSurface([cad.addCurveLoop([-interface_i, bond_free, -interface_j, axis_bond])])
            cad.synchronize()
            if split:  # one element per column along r, ``rows`` across the bond
                for c in cols_i + cols_j:
                    gmsh.model.mesh.setTransfiniteCurve(c, 2)
                for c in (split, axis_bond):
                    gmsh.model.mesh.setTransfiniteCurve(c, rows + 1)
                gmsh.model.mesh.setTransfiniteSurface(inner[0], "Alternate", [Di, Pi, Pj, Dj])

            groups = {
                (2, "sphere_i"): [sphere_i], (2, "sphere_j"): [sphere_j], (2, "bond"): [*inner, bond],
                (1, "loaded_i"): [loaded_i], (1, "loaded_j"): [loaded_j],
                (1, "axis"): [axis_i, axis_bond, axis_j],
                (1, "interface_i"): [*cols_i, interface_i], (1, "interface_j"): [*cols_j, interface_j],
                (1, "bond_free"): [bond_free],
            }
            if free_i:
                groups[(1, "free_i")] = [free_i]
            if free_j:
                groups[(1, "free_j")] = [free_j]

            # the half model's meshing options, with the per-sphere size law
            set_background(gmsh, pair_size(case, sizes, mesh_scale, grade_loaded_edge, layer_split=r1))
            set_meshing_options(gmsh, element_order)
            gmsh.model.mesh.generate(2)
            surfaces = [sphere_i, sphere_j, bond, *inner]
            fetched: dict = {}
            straightened, quality = (straighten_and_measure(gmsh, surfaces, elements=fetched) if element_order == 2
                                     else (0, None))
            mesh, quality = to_skfem(gmsh, groups, element_order, case.particle_radius, quality, fetched)
        cusp = 0
        if element_order == 2 and (cusp_i or cusp_j):  # the half model's rule at a zero-angle cusp
            mesh, cusp = straighten_degenerate(mesh)
    except ParameterError:
        raise
    except Exception as exc:  # gmsh raises plain Exceptions
        raise MeshError(f"gmsh failed to mesh the full pair for {case.label()}, mesh_scale={mesh_scale:g}: "
                        f"{exc}") from exc
    if quality <= 0.0:
        raise MeshError(f"non-positive element Jacobian (min scaled Jacobian {quality:.3g}) in the full pair for "
                        f"{case.label()}, mesh_scale={mesh_scale:g}")
    counts = {"elements": int(mesh.t.shape[1]), "nodes": int(mesh.doflocs.shape[1]), "straightened": straightened,
              "cusp_straightened": cusp}
    return AxisymmetricMesh(mesh, element_order, mesh_scale, quality, time.perf_counter() - t0, counts)


#: Name in the full pair of each half-model group: (upper copy, mirrored lower copy); None drops it.
_MIRROR_NAMES = {
    "sphere": ("sphere_j", "sphere_i"), "bond": ("bond", "bond"),
    "loaded": ("loaded_j", "loaded_i"), "axis": ("axis", "axis"), "free": ("free_j", "free_i"),
    "interface": ("interface_j", "interface_i"), "bond_free": ("bond_free", "bond_free"), "midplane": None,
}


def mirror_half_mesh(am: AxisymmetricMesh) -> AxisymmetricMesh:
    """The full pair made of a half-model mesh (the upper sphere j) and its mirror image in z = 0 (sphere i).

    Nodes on the mid-plane are shared; the mirrored triangles are reoriented.
    Only meaningful for an equal pair, whose full model it then solves on a
    mesh exactly mirror-symmetric about the gap's middle.
    """
    from skfem import MeshTri1, MeshTri2

    t0 = time.perf_counter()
    half = am.mesh
    p = half.doflocs
    n = p.shape[1]
    # each element's nodes in scikit-fem's order: vertices, then (for P2) the edges (0,1), (1,2), (0,2)
    t = half.dofs.element_dofs if am.element_order == 2 else half.t
    on_plane = p[1] == 0.0  # the mid-plane nodes: gmsh places them on the line z = 0 exactly
    image = np.where(on_plane, np.arange(n), np.arange(n) + n)
    flip = [0, 2, 1, 5, 4, 3] if am.element_order == 2 else [0, 2, 1]  # swap vertices 1, 2 and their edges
    t_all = np.hstack([t, image[t][flip]])
    p_all = np.hstack([p, p * np.array([[1.0], [-1.0]])])
    used, t_all = np.unique(t_all, return_inverse=True)
    t_all = t_all.reshape(len(flip), -1)
    cls = MeshTri2 if am.element_order == 2 else MeshTri1
    mesh = cls(np.ascontiguousarray(p_all[:, used]), np.ascontiguousarray(t_all), sort_t=False)
    # scikit-fem numbers the vertices by their sorted indices in t_all[:3]
    vertices = np.unique(t_all[:3])
    new_vertex = np.full(used.size, -1, dtype=np.int64)
    new_vertex[vertices] = np.arange(vertices.size)
    old_to_all = np.full(2 * n, -1, dtype=np.int64)
    old_to_all[used] = np.arange(used.size)

    def facets_of(ends):  # half-model vertex pairs -> facet indices of the full mesh
        return match_facets(mesh.facets, new_vertex[old_to_all[ends]], mesh.nvertices)

    boundaries: dict[str, list] = {}
    for name, facets in half.boundaries.items():
        names = _MIRROR_NAMES[name]
        if names is None:
            continue
        ends = half.facets[:, facets]
        for target, nodes in zip(names, (ends, image[ends])):
            boundaries.setdefault(target, []).append(facets_of(nodes))
    nt = half.t.shape[1]
    subdomains: dict[str, list] = {}
    for name, elements in half.subdomains.items():
        upper, lower = _MIRROR_NAMES[name]
        subdomains.setdefault(upper, []).append(elements)
        subdomains.setdefault(lower, []).append(elements + nt)
    mesh = with_names(mesh, {k: np.unique(np.concatenate(v)).astype(np.int32) for k, v in boundaries.items()},
                      {k: np.sort(np.concatenate(v)).astype(np.int32) for k, v in subdomains.items()})
    counts = {"elements": int(mesh.t.shape[1]), "nodes": int(mesh.doflocs.shape[1]),
              "straightened": 2 * am.counts.get("straightened", 0),
              "cusp_straightened": 2 * am.counts.get("cusp_straightened", 0)}
    return AxisymmetricMesh(mesh, am.element_order, am.mesh_scale, am.min_scaled_jacobian,
                            am.meshing_time_s + time.perf_counter() - t0, counts)
