r"""Three-dimensional model of two bonded spheres: the paper's ANSYS set-up in gmsh and scikit-fem.

The body is cut by the symmetry planes ``x = 0`` and ``y = 0`` (the paper's
quarter model, Pilkavicius et al. 2012, section 4.1) and by the gap's mid-plane
``z = 0``, so one eighth of it is meshed: the lower half of the upper sphere
(centre ``z_c = Rp + Lc/2``, the part with ``z <= z_c``) and the half bond
between ``z = 0`` and the sphere surface ``z_s(r) = z_c - sqrt(Rp**2 - r**2)``
for ``r <= Rb``.  The two volumes share their interface nodes (perfect bond).

Boundary conditions, all on named gmsh physical groups:

=============  ================================================================
``loaded``     equatorial disc ``z = z_c``: ``u_z = -u`` (``u = h/2``); ``u_x``,
               ``u_y`` free (``loaded_section="free"``) or zero (``"clamped"``)
``midplane``   bond bottom ``z = 0``: ``u_z = 0``
``sym_x``      ``x = 0``: ``u_x = 0``
``sym_y``      ``y = 0``: ``u_y = 0``
``free``       sphere surface for ``r > Rb`` and the bond's lateral surface
=============  ================================================================

The force of the whole body is four times the eighth model's reaction on the
loaded section.  Elements are 10-node (isoparametric, curved) tetrahedra as in
the paper, or 4-node ones.  Linear systems are solved directly when small and
otherwise by conjugate gradients preconditioned with smoothed-aggregation AMG
whose near-nullspace is the six rigid-body modes.

Mesh sizes are in units of ``Rp`` and all scale with ``mesh_scale``; the mesh is
graded toward the circle ``r = Rb`` where the bond's lateral surface meets the
sphere (a bimaterial stress singularity) and follows the local bond thickness
``z_s(r)`` in and near the bond.
"""

from __future__ import annotations

import math
import resource
import time
from contextlib import contextmanager
from dataclasses import dataclass, replace

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from skfem import Basis, ElementTetP1, ElementTetP2, ElementVector, MeshTet1, MeshTet2, asm
from skfem.models.elasticity import lame_parameters, linear_elasticity

from .case import BondedPair, ParameterError
from .fe import LOADED_SECTION_BCS, FEResult

__all__ = [
    "MeshSizes",
    "DEFAULT_SIZES",
    "PAPER_SIZES",
    "PHYSICAL_GROUPS",
    "JacobianError",
    "SolverError",
    "mesh_arrays",
    "build_mesh",
    "check_jacobians",
    "solve_level",
    "richardson",
    "solve",
    "meridian_uz",
]

#: Names of the gmsh physical groups (volumes first, then surfaces).
PHYSICAL_GROUPS = ("sphere", "bond", "loaded", "midplane", "sym_x", "sym_y", "free")

#: Refinement ratio between successive mesh levels of :func:`solve` (element size ratio).
REFINEMENT_RATIO = 1.5

#: Caps of :func:`solve`: refinement stops, with ``converged=False``, before a
#: level of more than ``MAX_DOFS`` dofs or beyond ``MAX_LEVELS`` levels.  For
#: scale: the paper's mesh recipe, 1.84M P2 dofs, took 25 min (16 of them
#: assembling) and 10.1 GB on this project's 2-core machine
#: (benchmarks/bench_solid3d.py --paper); a 785k-dof level of this project's
#: meshes took 4 min and 4.4 GB.
MAX_DOFS = 1_000_000
MAX_LEVELS = 6

#: ``estimated_rel_error`` of :func:`solve` is this times the Richardson
#: distance, the factor the axisymmetric model uses (validated there on a panel
#: of cases), so that both models' estimates mean the same.  On the lambda =
#: 0.6 case (P2, levels 2.25, 1.5, 1) the raw distance was 1.1 times the true error.
SAFETY_FACTOR = 3.0

#: Coarsest mesh scale accepted: beyond it the far-field elements are larger
#: than the sphere and gmsh can fail (it does at 6.75 for Rb = Rp).
MAX_MESH_SCALE = 5.0

#: Systems with fewer unknowns than this are solved directly (SuperLU).
DIRECT_MAX_DOFS = 5_000


class JacobianError(ValueError):
    """An element has a non-positive Jacobian determinant (inverted or degenerate)."""


class SolverError(RuntimeError):
    """The linear solver's result does not satisfy the equations to the tolerance asked for."""


@dataclass(frozen=True)
class MeshSizes:
    """Target element sizes in units of ``Rp`` at ``mesh_scale = 1``; every size scales with ``mesh_scale``.

    With ``lam = Rb/Rp`` and ``h_c = min(corner, corner_per_radius * lam)``, the
    size at a point is the least of

    * ``h_c + growth * d_c``, ``d_c`` the distance to the circle ``r = Rb`` on
      the sphere surface (the bimaterial corner);
    * ``max(h_c, bond * z_s(min(r, Rb))) + growth * d_i``, ``d_i`` the distance
      to the sphere-bond interface and ``z_s(r)`` the local bond thickness;
    * ``bond_per_radius * lam + growth * d_i`` (resolves small bonds);
    * ``far``.

    ``corner_power = q`` makes ``h_c`` scale as ``mesh_scale**q`` while every
    other size scales as ``mesh_scale``: ``q = 1`` (default) is plain uniform
    scaling; ``q = 2`` refines the corner faster, which restores a higher
    convergence order where the corner singularity is strong (a small stiff
    bond: observed order 1.3 with q = 1, about 2 with q = 2 on the finest levels).

    ``fine_radius > 0`` switches to the paper's two-zone recipe instead:
    ``fine`` inside a "fictive sphere" of radius ``max(fine_radius, lam +
    fine_radius - 0.2)`` about the contact point (the origin), ``far`` elsewhere.
    """

    far: float = 0.25
    corner: float = 0.02
    corner_per_radius: float = 0.1
    growth: float = 0.3
    bond: float = 0.6
    bond_per_radius: float = 0.2
    corner_power: float = 1.0
    fine: float = 0.0
    fine_radius: float = 0.0


DEFAULT_SIZES = MeshSizes()

#: The paper's mesh (section 4.1): about 0.007 Rp in a fictive sphere around
#: the bond zone, enlarged for Rb > 0.5 Rp, and 0.07 Rp elsewhere.
#: The fictive sphere's radius is not given; 0.44 Rp about the contact point
#: gives the paper's element count at Rb = 0.2 Rp (891,960 in its quarter
#: model; 446k tets here in one eighth), and for larger bonds it keeps the
#: same 0.24 Rp margin around the bond.
PAPER_SIZES = MeshSizes(far=0.07, fine=0.007, fine_radius=0.44)


# ---------------------------------------------------------------------------
# Geometry and mesh (gmsh)
# ---------------------------------------------------------------------------


def _check_options(element_order: int, loaded_section: str, mesh_scale: float) -> None:
    if element_order not in (1, 2):
        raise ParameterError(f"element_order must be 1 or 2, got {element_order!r}")
    if loaded_section not in LOADED_SECTION_BCS:
        raise ParameterError(f"loaded_section must be one of {LOADED_SECTION_BCS}, got {loaded_section!r}")
    if not (isinstance(mesh_scale, (int, float)) and math.isfinite(mesh_scale) and 0.02 <= mesh_scale <= MAX_MESH_SCALE):
        raise ParameterError(f"mesh_scale must be a number in [0.02, {MAX_MESH_SCALE:g}], got {mesh_scale!r}")


#: gmsh options set for every mesh: one thread and a fixed seed make meshing
#: deterministic; only the size fields set element sizes.
GMSH_OPTIONS = {
    "General.Terminal": 0,
    "General.NumThreads": 1,
    "Mesh.MaxNumThreads1D": 1,
    "Mesh.MaxNumThreads2D": 1,
    "Mesh.MaxNumThreads3D": 1,
    "Mesh.RandomSeed": 1,
    "Mesh.RandomFactor": 1e-9,
    "Mesh.Algorithm": 6,  # Frontal-Delaunay surfaces
    "Mesh.Algorithm3D": 1,  # Delaunay volumes
    "Mesh.Optimize": 1,
    "Mesh.MeshSizeFromPoints": 0,
    "Mesh.MeshSizeFromCurvature": 0,
    "Mesh.MeshSizeExtendFromBoundary": 0,
    "Mesh.SecondOrderLinear": 0,  # curved: P2 nodes on the true surfaces
    "Mesh.HighOrderOptimize": 0,  # too slow at the Rb = Rp sliver; see _straighten_inverted
    # Connected facets meeting at a small dihedral angle are legitimate here: the
    # sphere meets the cylinder r = Rb = Rp tangentially (a zero-angle sliver).
    "Mesh.AngleToleranceFacetOverlap": 0.0,
}


@contextmanager
def _gmsh_session():
    """A fresh gmsh model with the options that make meshing deterministic."""
    import gmsh

    owner = not gmsh.isInitialized()
    if owner:
        gmsh.initialize(readConfigFiles=False)
    gmsh.model.add("bondcontact_solid3d")
    try:
        for name, value in GMSH_OPTIONS.items():
            gmsh.option.setNumber(name, value)
        yield gmsh
    finally:
        gmsh.model.remove()
        if owner:
            gmsh.finalize()


def _geometry(gmsh, lam: float, gap: float) -> dict:
    """Build the one-eighth body in units of Rp; return its entities by role."""
    occ = gmsh.model.occ
    zc = 1.0 + 0.5 * gap
    ball = occ.addSphere(0, 0, zc, 1.0)
    big = 1.2
    box = occ.addBox(0, 0, zc - big, big, big, big)
    sphere, _ = occ.intersect([(3, ball)], [(3, box)], removeObject=False, removeTool=True)
    cyl = occ.addCylinder(0, 0, 0, 0, 0, zc, lam)
    quad = occ.addBox(0, 0, -0.1, big, big, zc + 0.2)
    cylq, _ = occ.intersect([(3, cyl)], [(3, quad)])
    bond, _ = occ.cut(cylq, [(3, ball)])
    _, pieces = occ.fragment(sphere, bond)
    occ.synchronize()
    sphere_vols = sorted(t for _, t in pieces[0])
    bond_vols = sorted(t for _, t in pieces[1])
    if not sphere_vols or not bond_vols:
        raise RuntimeError(f"OCC geometry failed for Rb/Rp={lam:g}, Lc/Rp={gap:g}")

    def faces(vols):
        return {t for v in vols for _, t in gmsh.model.getBoundary([(3, v)], combined=False, oriented=False)}

    s_faces, b_faces = faces(sphere_vols), faces(bond_vols)
    interface = s_faces & b_faces
    tol = 1e-5  # OCC pads bounding boxes by about 1e-7
    groups = {"loaded": [], "midplane": [], "sym_x": [], "sym_y": [], "free": []}
    for f in sorted(s_faces ^ b_faces):
        x0, y0, z0, x1, y1, z1 = gmsh.model.getBoundingBox(2, f)
        if abs(x1 - x0) < tol and abs(x0) < tol:
            groups["sym_x"].append(f)
        elif abs(y1 - y0) < tol and abs(y0) < tol:
            groups["sym_y"].append(f)
        elif abs(z1 - z0) < tol and abs(z0 - zc) < tol:
            groups["loaded"].append(f)
        elif abs(z1 - z0) < tol and abs(z0) < tol:
            groups["midplane"].append(f)
        else:
            groups["free"].append(f)

    def curves(surfs):
        return {t for s in surfs for _, t in gmsh.model.getBoundary([(2, s)], combined=False, oriented=False)}

    corner = sorted(curves(groups["free"]) & curves(interface))
    if not all(groups.values()) or len(corner) != 1:
        raise RuntimeError(f"unexpected topology for Rb/Rp={lam:g}, Lc/Rp={gap:g}: {groups}, corner {corner}")
    return {"sphere": sphere_vols, "bond": bond_vols, **groups, "interface": sorted(interface), "corner": corner}


def _size_fields(gmsh, ent: dict, lam: float, gap: float, s: float, sizes: MeshSizes) -> None:
    """Set the background size field of :class:`MeshSizes` (coordinates in units of Rp)."""
    field = gmsh.model.mesh.field
    zc = 1.0 + 0.5 * gap
    if sizes.fine_radius > 0:  # the paper's two-zone recipe
        ball = field.add("Ball")
        radius = max(sizes.fine_radius, lam + sizes.fine_radius - 0.2)
        for k, v in {"Radius": radius, "VIn": s * sizes.fine, "VOut": s * sizes.far}.items():
            field.setNumber(ball, k, v)
        field.setAsBackgroundMesh(ball)
        return
    hc = s**sizes.corner_power * min(sizes.corner, sizes.corner_per_radius * lam)
    g = s * sizes.growth
    # Distances in closed form (gmsh's sampled Distance field on the interface
    # cost 6 s per mesh for a small bond): to the corner circle, and to the
    # interface cap, which is the radial distance to the sphere inside the
    # cap's cone about the sphere's centre and the distance to its rim outside.
    cos_cap = math.sqrt(1.0 - lam * lam)
    dr, dz = f"(Sqrt(x*x + y*y) - {lam!r})", f"(z - {zc - cos_cap!r})"
    d_corner = f"Sqrt({dr}*{dr} + {dz}*{dz})"
    rho = f"Sqrt(x*x + y*y + (z - {zc!r})*(z - {zc!r}))"
    in_cone = f"Step({zc!r} - z - {cos_cap!r}*{rho})"
    d_interface = f"({in_cone}*Abs({rho} - 1) + (1 - {in_cone})*{d_corner})"
    thick = f"({zc!r} - Sqrt(1 - Min(x*x + y*y, {lam * lam!r})))"
    exprs = [
        f"{hc!r} + {g!r}*{d_corner}",
        f"Max({hc!r}, {s * sizes.bond!r}*{thick}) + {g!r}*{d_interface}",
        f"{s * sizes.bond_per_radius * lam!r} + {g!r}*{d_interface}",
    ]
    ids = []
    for expr in exprs:
        ids.append(field.add("MathEval"))
        field.setString(ids[-1], "F", expr)
    least = field.add("Min")
    field.setNumbers(least, "FieldsList", ids)
    field.setAsBackgroundMesh(least)


def mesh_arrays(
    case: BondedPair, mesh_scale: float = 1.0, element_order: int = 2, sizes: MeshSizes = DEFAULT_SIZES
) -> dict:
    """Mesh the one-eighth body with gmsh and return plain arrays, in units of ``Rp``.

    Returns ``{"nodes": (3, n) float, "tets": {"sphere"|"bond": (4 or 10, m)
    int}, "tris": {surface group: (3, k) int corner nodes}, "tet_local": gmsh's
    reference coordinates of the tet's nodes}``; node indices are columns of
    ``nodes``.  The same input gives the same arrays (one thread, fixed seed).
    """
    _check_options(element_order, "free", mesh_scale)
    lam, gap = case.bond_radius_ratio, case.gap_ratio
    with _gmsh_session() as gmsh:
        ent = _geometry(gmsh, lam, gap)
        for name in PHYSICAL_GROUPS + ("interface",):
            dim = 3 if name in ("sphere", "bond") else 2
            gmsh.model.addPhysicalGroup(dim, ent[name], name=name)
        _size_fields(gmsh, ent, lam, gap, float(mesh_scale), sizes)
        gmsh.option.setNumber("Mesh.MeshSizeMax", mesh_scale * sizes.far)
        gmsh.model.mesh.generate(3)
        if element_order == 2:
            gmsh.model.mesh.setOrder(2)
        tags, coords, _ = gmsh.model.mesh.getNodes()
        index = np.full(int(tags.max()) + 1, -1, dtype=np.int64)
        index[tags.astype(np.int64)] = np.arange(tags.size)
        nodes = coords.reshape(-1, 3).T.copy()
        tet_type = 4 if element_order == 1 else 11
        nper = 4 if element_order == 1 else 10
        tets, tris = {}, {}
        for name in ("sphere", "bond"):
            blocks = []
            for v in ent[name]:
                etypes, _, enodes = gmsh.model.mesh.getElements(3, v)
                for et, en in zip(etypes, enodes):
                    if et != tet_type:
                        raise RuntimeError(f"gmsh produced element type {et} in volume {v}, expected {tet_type}")
                    blocks.append(index[en.astype(np.int64)].reshape(-1, nper).T)
            tets[name] = np.hstack(blocks)
        for name in PHYSICAL_GROUPS[2:] + ("interface",):
            blocks = []
            for f in ent[name]:
                for et, en in zip(*gmsh.model.mesh.getElements(2, f)[::2]):
                    nn = gmsh.model.mesh.getElementProperties(et)[3]
                    blocks.append(index[en.astype(np.int64)].reshape(-1, nn)[:, :3].T)
            tris[name] = np.hstack(blocks)
        local = np.reshape(gmsh.model.mesh.getElementProperties(tet_type)[4], (nper, 3)).T
    return {"nodes": nodes, "tets": tets, "tris": tris, "tet_local": local}


def _skfem_edge_order(local: np.ndarray) -> np.ndarray:
    """Permutation taking gmsh's 10-node tet order to scikit-fem's (vertices, then refdom edges)."""
    ref = MeshTet1.elem.refdom
    if not np.allclose(local[:, :4], ref.p):
        raise RuntimeError("gmsh and scikit-fem reference tetrahedra differ")
    perm = [0, 1, 2, 3]
    for a, b in ref.edges:
        mid = 0.5 * (ref.p[:, a] + ref.p[:, b])
        perm.append(4 + int(np.argmin(np.linalg.norm(local[:, 4:] - mid[:, None], axis=0))))
    if sorted(perm) != list(range(10)):
        raise RuntimeError(f"cannot match gmsh's 10-node tet to scikit-fem's: {perm}")
    return np.array(perm)


def _facet_index(mesh, tris: np.ndarray) -> np.ndarray:
    """Indices in ``mesh.facets`` of the triangles ``tris`` (3, k) (vertex indices)."""
    nv = np.int64(mesh.nvertices)
    if nv > 2_000_000:
        raise ValueError("too many vertices for 64-bit facet keys")

    def key(f):
        f = np.sort(f.astype(np.int64), axis=0)
        return (f[0] * nv + f[1]) * nv + f[2]

    kf = key(mesh.facets)
    order = np.argsort(kf)
    kt = key(tris)
    pos = np.searchsorted(kf, kt, sorter=order)
    pos = np.minimum(pos, kf.size - 1)
    found = order[pos]
    if not np.array_equal(kf[found], kt):
        raise RuntimeError("boundary triangles do not match mesh facets")
    return np.unique(found)


def build_mesh(
    case: BondedPair, mesh_scale: float = 1.0, element_order: int = 2, sizes: MeshSizes = DEFAULT_SIZES
):
    """The scikit-fem mesh (in metres) of the one-eighth body, with named subdomains and boundaries.

    ``MeshTet2`` (curved 10-node geometry) for ``element_order=2``, ``MeshTet1`` otherwise.
    """
    arr = mesh_arrays(case, mesh_scale, element_order, sizes)
    t_all = np.hstack([arr["tets"]["sphere"], arr["tets"]["bond"]])
    nsph = arr["tets"]["sphere"].shape[1]
    verts = np.unique(t_all[:4])
    renum = np.full(arr["nodes"].shape[1], -1, dtype=np.int64)
    renum[verts] = np.arange(verts.size)
    p = arr["nodes"] * case.Rp
    if element_order == 1:
        t = renum[t_all]
        cls, doflocs = MeshTet1, p[:, verts]
    else:
        t_all = t_all[_skfem_edge_order(arr["tet_local"])]
        mids = np.unique(t_all[4:])
        renum[mids] = verts.size + np.arange(mids.size)
        t = renum[t_all]
        cls, doflocs = MeshTet2, np.hstack([p[:, verts], p[:, mids]])
    mesh = cls(np.ascontiguousarray(doflocs), np.ascontiguousarray(t, dtype=np.int32))
    straightened = _straighten_inverted(mesh) if element_order == 2 else 0
    boundaries = {name: _facet_index(mesh, renum[tri]) for name, tri in arr["tris"].items()}
    subdomains = {"sphere": np.arange(nsph), "bond": np.arange(nsph, t.shape[1])}
    mesh = replace(mesh, _boundaries=boundaries, _subdomains=subdomains)
    mesh.straightened = straightened  # elements whose curved edges were made straight
    return mesh


def _min_det(mesh, intorder: int) -> np.ndarray:
    """Least Jacobian determinant of each element over its nodes and quadrature points."""
    from skfem.quadrature import get_quadrature

    X, _ = get_quadrature(mesh.elem.refdom, intorder)
    pts = np.hstack([mesh.elem.doflocs.T, X])
    mesh.__dict__.pop("_cached_mapping", None)  # Jacobians are cached by scikit-fem
    with np.errstate(all="ignore"):
        try:
            det = np.atleast_2d(mesh._mapping().detDF(pts))
        except ValueError as err:  # scikit-fem raises on an exactly zero determinant
            raise JacobianError(str(err)) from err
    return det.min(axis=1)


def _affine_det(mesh) -> np.ndarray:
    """Jacobian determinant of each element's straight 4-node tet (six times its signed volume)."""
    p = mesh.doflocs[:, mesh.t[:4]]
    return np.einsum("ij,ij->j", np.cross((p[:, 1] - p[:, 0]).T, (p[:, 2] - p[:, 0]).T).T, p[:, 3] - p[:, 0])


def _straighten_inverted(mesh, min_ratio: float = 0.1, max_passes: int = 20) -> int:
    """Straighten the 10-node tets that curving has inverted or nearly so.

    Curving thin elements onto a curved surface can invert them: the
    zero-angle sliver where the sphere meets the cylinder r = Rb = Rp does.
    Elements whose least Jacobian determinant is below ``min_ratio`` times
    their straight tet's get their mid-edge nodes moved back to the edge
    midpoints; neighbours sharing those edges are rechecked.  A straight
    10-node tet is exactly as valid as its corners, so this ends; the geometry
    changes only by the chord sag of those elements.  Returns how many were
    straightened (none except near that sliver).
    """
    done = np.zeros(mesh.t.shape[1], dtype=bool)
    affine = _affine_det(mesh)
    for _ in range(max_passes):
        bad = np.flatnonzero(~(_min_det(mesh, INTORDER[2]) > min_ratio * affine) & ~done)
        if bad.size == 0:
            break
        done[bad] = True
        e = np.unique(mesh.t2e[:, bad])
        mesh.doflocs[:, mesh.dofs.edge_dofs[0, e]] = 0.5 * (
            mesh.doflocs[:, mesh.edges[0, e]] + mesh.doflocs[:, mesh.edges[1, e]]
        )
        mesh.__dict__.pop("_cached_mapping", None)  # scikit-fem caches the Jacobians
    return int(done.sum())


def check_jacobians(mesh, intorder: int) -> float:
    """Return the least Jacobian determinant over every element's nodes and quadrature points.

    Raises :class:`JacobianError` if any is not positive: an inverted or
    degenerate element is never used silently (scikit-fem itself integrates
    with ``|det J|``).
    """
    worst = _min_det(mesh, intorder)
    bad = np.flatnonzero(~(worst > 0))
    if bad.size:
        raise JacobianError(
            f"{bad.size} of {mesh.t.shape[1]} elements have a non-positive Jacobian determinant "
            f"(least {worst.min():.3e}, e.g. element {bad[0]})"
        )
    return float(worst.min())


# ---------------------------------------------------------------------------
# Assembly and linear solve
# ---------------------------------------------------------------------------


#: Quadrature order per element order.  P1: the strain is constant, one point
#: is exact.  P2 on curved (isoparametric) 10-node tets: ``cof(J) grad v`` is
#: cubic in the reference coordinates, so degree 3 (5 points) is the least that
#: passes the constant-stress patch test exactly; degree 2 misses it by 2e-6
#: (tests/test_solid3d.py::test_patch_test).
INTORDER = {1: 1, 2: 3}


def _basis(mesh, element_order: int, elements=None):
    elem = ElementTetP2() if element_order == 2 else ElementTetP1()
    return Basis(mesh, ElementVector(elem), elements=elements, intorder=INTORDER[element_order])


#: Elements assembled at a time: scikit-fem holds (local dofs)^2 COO triplets
#: per element (900 for P2), so chunks bound the assembly's peak memory
#: (about 1 GB per chunk for P2) at any mesh size.
ASSEMBLY_CHUNK = 40_000


def _stiffness(mesh, case: BondedPair, element_order: int, nthreads: int = 2):
    """Global stiffness matrix, one ``linear_elasticity`` form per material subdomain."""
    parts = []
    for name, E, nu in (("sphere", case.Ep, case.poisson), ("bond", case.Eb, case.poisson_bond)):
        form = linear_elasticity(*lame_parameters(E, nu))
        elements = mesh.subdomains[name]
        for start in range(0, elements.size, ASSEMBLY_CHUNK):
            basis = _basis(mesh, element_order, elements=elements[start : start + ASSEMBLY_CHUNK])
            parts.append(asm(form, basis, nthreads=nthreads).tocsr())
    while len(parts) > 1:  # pairwise sums keep every addition balanced
        parts = [parts[i] + parts[i + 1] if i + 1 < len(parts) else parts[i] for i in range(0, len(parts), 2)]
    return parts[0]


def _rigid_body_modes(basis, length: float) -> np.ndarray:
    """The six rigid-body displacement fields at the dofs (3 translations, 3 rotations about the origin)."""
    x, y, z = basis.doflocs / length
    comp = np.empty(basis.N, dtype=np.int64)
    for c, ix in enumerate(basis.split_indices()):
        comp[ix] = c
    cx, cy, cz = (comp == c for c in range(3))
    zero = np.zeros(basis.N)
    return np.column_stack([
        cx, cy, cz,
        np.where(cy, -z, zero) + np.where(cz, y, zero),  # about x: (0, -z, y)
        np.where(cz, -x, zero) + np.where(cx, z, zero),  # about y: (z, 0, -x)
        np.where(cx, -y, zero) + np.where(cy, x, zero),  # about z: (-y, x, 0)
    ]).astype(float)


def _solve_system(K, x, D, basis, length, tol: float, direct_max_dofs: int) -> tuple[np.ndarray, dict]:
    """Solve ``K x = 0`` on the free dofs with ``x[D]`` prescribed; return ``x`` and solver info.

    Raises :class:`SolverError` unless ``||b - A x|| <= tol ||b||`` on the free dofs.
    """
    N = K.shape[0]
    free = np.ones(N, dtype=bool)
    free[D] = False
    b = -(K @ np.where(free, 0.0, x))
    b[~free] = 0.0
    info = {"method": "", "iterations": 0}
    if free.sum() < direct_max_dofs:
        A = K[free][:, free].tocsc()
        xf = spla.splu(A, permc_spec="MMD_AT_PLUS_A").solve(b[free])
        r = b[free] - A @ xf
        info["method"] = "direct (SuperLU)"
    else:
        import pyamg

        # Keep the full size, so that aggregation sees 3x3 nodal blocks: the
        # prescribed dofs become scaled identity rows decoupled from the rest.
        P = sp.diags(free.astype(float))
        d = float(K.diagonal()[free].mean())
        A = (P @ K @ P + sp.diags(d * (~free).astype(float))).tocsr()
        if all(np.array_equal(ix, np.arange(c, N, 3)) for c, ix in enumerate(basis.split_indices())):
            A = A.tobsr(blocksize=(3, 3))
        B = _rigid_body_modes(basis, length)
        B[~free] = 0.0
        # 'splu' on the coarsest level: the default dense 'pinv' is slow with
        # threaded BLAS on a busy machine.
        ml = pyamg.smoothed_aggregation_solver(
            A, B=B, symmetry="hermitian", strength="symmetric", max_coarse=500, coarse_solver="splu"
        )
        res: list = []
        xa = ml.solve(b, tol=0.5 * tol, maxiter=2000, accel="cg", residuals=res)
        xf = xa[free]
        r = (b - A @ xa)[free]  # rows of free dofs of A are those of K
        info.update(method="CG + smoothed-aggregation AMG", iterations=len(res) - 1, levels=len(ml.levels))
    nb = np.linalg.norm(b[free])
    rel = float(np.linalg.norm(r) / nb) if nb > 0 else float(np.linalg.norm(r))
    info["relative_residual"] = rel
    if not rel <= tol:
        raise SolverError(f"relative residual {rel:.2e} > {tol:.0e} after {info['method']}")
    out = x.copy()
    out[free] = xf
    return out, info


@contextmanager
def _single_threaded_blas():
    """Run OpenBLAS (numpy's and scipy's copies) on one thread inside the block, then restore.

    The solve's BLAS calls are vector inner products and small dense blocks,
    which gain nothing from threads; on a busy machine OpenBLAS's thread
    hand-offs made them 10-100 times slower (a 28k-dof solve: 9.5 s instead of
    3.8 s).  This does what ``threadpoolctl.threadpool_limits(1)`` does for
    OpenBLAS on Linux; elsewhere it does nothing.
    """
    import ctypes

    handles = []
    try:
        with open("/proc/self/maps") as maps:
            paths = sorted({line.split()[-1] for line in maps if "openblas" in line.rsplit("/", 1)[-1].lower()})
    except OSError:
        paths = []
    for path in paths:
        lib = ctypes.CDLL(path)
        for prefix in ("scipy_openblas_", "openblas_"):
            for suffix in ("64_", ""):
                get = getattr(lib, f"{prefix}get_num_threads{suffix}", None)
                put = getattr(lib, f"{prefix}set_num_threads{suffix}", None)
                if get is not None and put is not None:
                    handles.append((put, get()))
                    put(1)
                    break
            else:
                continue
            break
    try:
        yield
    finally:
        for put, n in handles:
            put(n)


def _peak_rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _dirichlet(basis, loaded_section: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Prescribed dofs, all from the physical groups: (all of them, loaded u_z, mid-plane u_z)."""
    loaded = basis.get_dofs("loaded")
    Dz = loaded.all("u^3")
    mid = basis.get_dofs("midplane").all("u^3")
    D = [Dz, mid, basis.get_dofs("sym_x").all("u^1"), basis.get_dofs("sym_y").all("u^2")]
    if loaded_section == "clamped":
        D += [loaded.all("u^1"), loaded.all("u^2")]
    return np.unique(np.concatenate(D)), Dz, mid


def _solve_mesh(mesh, case: BondedPair, element_order: int, loaded_section: str, solver_tol: float, direct_max_dofs: int):
    """Assemble and solve on ``mesh``; the force is four times the eighth's reaction."""
    with _single_threaded_blas():
        t0 = time.perf_counter()
        check_jacobians(mesh, INTORDER[element_order])
        K = _stiffness(mesh, case, element_order)
        basis = _basis(mesh, element_order)
        t1 = time.perf_counter()
        D, Dz, mid = _dirichlet(basis, loaded_section)
        x = np.zeros(K.shape[0])
        x[Dz] = -case.u
        x, info = _solve_system(K, x, D, basis, case.Rp, solver_tol, direct_max_dofs)
        t2 = time.perf_counter()
    reaction = K @ x
    return {
        "force": 4.0 * abs(reaction[Dz].sum()),
        "midplane_force": 4.0 * abs(reaction[mid].sum()),
        "ndofs": int(K.shape[0]),
        "x": x,
        "basis": basis,
        "solver": info,
        "t_assemble": t1 - t0,
        "t_solve": t2 - t1,
    }


def solve_level(
    case: BondedPair,
    mesh_scale: float = 1.0,
    element_order: int = 2,
    loaded_section: str = "free",
    sizes: MeshSizes = DEFAULT_SIZES,
    solver_tol: float = 1e-8,
    direct_max_dofs: int = DIRECT_MAX_DOFS,
) -> dict:
    """Mesh and solve one level; return force, dofs, timings and peak memory.

    Keys: ``force_N`` (whole body), ``midplane_force_N``, ``ndofs``,
    ``nelements``, ``mesh_scale``, ``timings`` (``mesh``, ``assemble``, ``solve``
    in seconds), ``peak_rss_mb`` (the process's high-water mark so far), ``solver``.
    """
    _check_options(element_order, loaded_section, mesh_scale)
    t0 = time.perf_counter()
    mesh = build_mesh(case, mesh_scale, element_order, sizes)
    t_mesh = time.perf_counter() - t0
    out = _solve_mesh(mesh, case, element_order, loaded_section, solver_tol, direct_max_dofs)
    return {
        "mesh_scale": float(mesh_scale),
        "element_order": element_order,
        "force_N": out["force"],
        "midplane_force_N": out["midplane_force"],
        "ndofs": out["ndofs"],
        "nelements": int(mesh.t.shape[1]),
        "timings": {"mesh": t_mesh, "assemble": out["t_assemble"], "solve": out["t_solve"]},
        "peak_rss_mb": _peak_rss_mb(),
        "solver": out["solver"],
    }


def richardson(scales, forces, order_bounds=(0.5, 4.0)) -> dict:
    """Richardson extrapolation of the force over mesh levels ordered coarse to fine.

    ``scales`` are the levels' mesh scales (proportional to element size).
    With three or more levels the order ``p`` is observed from the finest
    three (ratios may differ).  It is used if the last two differences have
    the same sign and shrink, clipped to ``order_bounds``; otherwise, or with
    two levels, the lower bound is used, which overstates the error (with
    ``lo = 0.5`` and ratio 1.5 it is 4.4 times the last difference).

    Returns ``extrapolated``, ``observed_order`` (nan if not observed),
    ``order_used``, ``rel_error = |F_fine - F_extrapolated| / |F_extrapolated|``
    and ``gci``, the grid convergence index (safety factor 1.25 with an
    observed order, 3 otherwise; Roache 1998).
    """
    s = np.asarray(scales, dtype=float)
    F = np.asarray(forces, dtype=float)
    nan = float("nan")
    if s.size < 2:
        return {"extrapolated": nan, "observed_order": nan, "order_used": nan, "rel_error": float("inf"), "gci": float("inf")}
    r21 = s[-2] / s[-1]
    e21 = F[-1] - F[-2]
    p_obs = nan
    if s.size >= 3:
        e32 = F[-2] - F[-3]
        r32 = s[-3] / s[-2]
        if e21 * e32 > 0 and abs(e21) < abs(e32):
            # e32/e21 = r21^p (r32^p - 1) / (r21^p - 1), increasing in p
            from scipy.optimize import brentq

            def g(p):
                return r21**p * (r32**p - 1) / (r21**p - 1) - e32 / e21

            if g(1e-3) < 0 < g(30.0):
                p_obs = float(brentq(g, 1e-3, 30.0))
    lo, hi = order_bounds
    observed = math.isfinite(p_obs)
    p = min(max(p_obs, lo), hi) if observed else lo
    Fx = F[-1] + e21 / (r21**p - 1)
    rel = abs(F[-1] - Fx) / abs(Fx) if Fx != 0 else float("inf")
    return {
        "extrapolated": float(Fx),
        "observed_order": p_obs,
        "order_used": float(p),
        "rel_error": float(rel),
        "gci": float((1.25 if observed else 3.0) * rel),
    }


def solve(
    case: BondedPair,
    rtol: float = 1e-3,
    loaded_section: str = "free",
    element_order: int = 2,
    mesh_scale: float | None = None,
    levels: int = 3,
    max_levels: int = MAX_LEVELS,
    max_dofs: int = MAX_DOFS,
    sizes: MeshSizes = DEFAULT_SIZES,
    solver_tol: float = 1e-8,
    direct_max_dofs: int = DIRECT_MAX_DOFS,
    safety: float = SAFETY_FACTOR,
) -> FEResult:
    """Solve ``case`` on the 3D one-eighth model, refining until the force's estimated error is below ``rtol``.

    First ``levels`` (>= 2) levels are solved whose mesh scales end at
    ``mesh_scale`` (default 1.0), each coarser one :data:`REFINEMENT_RATIO`
    times the next; then finer levels follow while ``safety`` times the
    Richardson distance (:func:`richardson`) exceeds ``rtol``.  Refinement
    stops, with ``converged=False``, before a level that would pass
    ``max_dofs`` (predicted from the growth between the last two levels) or
    ``max_levels``.  ``normal_force_N`` is the finest level's force and
    ``estimated_rel_error`` its estimated relative error.
    """
    from .case import check

    rtol = check("rtol", rtol)
    finest = 1.0 if mesh_scale is None else float(mesh_scale)
    _check_options(element_order, loaded_section, finest)
    if not 2 <= levels <= max_levels:
        raise ParameterError(f"levels must be in [2, max_levels={max_levels}], got {levels}")
    coarsest = finest * REFINEMENT_RATIO ** (levels - 1)
    if coarsest > MAX_MESH_SCALE:
        raise ParameterError(
            f"the coarsest of {levels} levels ending at mesh_scale {finest:g} would be {coarsest:g} > "
            f"{MAX_MESH_SCALE:g}; lower mesh_scale or levels"
        )
    t_start = time.perf_counter()
    done: list[dict] = []
    k = 1 - levels  # scale = finest / ratio**k
    est = richardson([], [])
    converged = False
    while True:
        lev = solve_level(case, finest / REFINEMENT_RATIO**k, element_order, loaded_section, sizes, solver_tol, direct_max_dofs)
        done.append(lev)
        k += 1
        est = richardson(
            [d["mesh_scale"] for d in done], [d["force_N"] for d in done], order_bounds=(0.5, 2.0 * element_order)
        )
        if len(done) >= levels and safety * est["rel_error"] <= rtol:
            converged = True
            break
        if len(done) >= levels:
            growth = done[-1]["ndofs"] / done[-2]["ndofs"]  # about ratio**3; more with corner_power > 1
            if len(done) >= max_levels or lev["ndofs"] * growth > max_dofs:
                break
    fine = done[-1]
    F = fine["force_N"]
    return FEResult(
        model="3d",
        normal_force_N=F,
        normal_force_normalised=F / (case.Ep * case.Rp**2),
        stiffness_N_per_m=F / case.h,
        estimated_rel_error=safety * est["rel_error"],
        ndofs=fine["ndofs"],
        wall_time_s=time.perf_counter() - t_start,
        extrapolated_force_N=est["extrapolated"],
        observed_order=est["observed_order"],
        midplane_force_N=fine["midplane_force_N"],
        loaded_section=loaded_section,
        element_order=element_order,
        mesh_scale=fine["mesh_scale"],
        converged=converged,
        levels=[
            {"mesh_scale": d["mesh_scale"], "ndofs": d["ndofs"], "force": d["force_N"], "timings": d["timings"]}
            for d in done
        ],
        timings={key: sum(d["timings"][key] for d in done) for key in ("mesh", "assemble", "solve")},
        case=case.as_dict(),
    )


def meridian_uz(
    case: BondedPair,
    mesh_scale: float = 1.0,
    element_order: int = 2,
    loaded_section: str = "free",
    sizes: MeshSizes = DEFAULT_SIZES,
) -> dict:
    """``u_z`` on the meridian section ``y = 0`` (the ``sym_y`` face), for Fig. 11.

    Returns ``x``, ``z`` (m, vertex coordinates on the face, z from the
    mid-plane), ``uz`` (m) at those vertices, ``triangles`` (k, 3) indices into
    them, ``material`` per triangle ("sphere" or "bond") and ``force_N``.
    Mirror ``z -> -z`` (and ``uz -> -uz``) for the lower sphere, ``x -> -x`` for the left half.
    """
    _check_options(element_order, loaded_section, mesh_scale)
    mesh = build_mesh(case, mesh_scale, element_order, sizes)
    out = _solve_mesh(mesh, case, element_order, loaded_section, 1e-8, DIRECT_MAX_DOFS)
    basis = out["basis"]
    facets = mesh.boundaries["sym_y"]
    tri = mesh.facets[:, facets]
    verts, inv = np.unique(tri, return_inverse=True)
    uz = out["x"][basis.nodal_dofs[2, verts]]
    in_bond = np.zeros(mesh.t.shape[1], dtype=bool)
    in_bond[mesh.subdomains["bond"]] = True
    material = np.where(in_bond[mesh.f2t[0, facets]], "bond", "sphere")
    return {
        "x": mesh.p[0, verts].copy(),
        "z": mesh.p[2, verts].copy(),
        "uz": uz,
        "triangles": inv.reshape(3, -1).T,
        "material": material,
        "force_N": out["force"],
    }
