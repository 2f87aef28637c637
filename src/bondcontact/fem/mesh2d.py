r"""Parametric gmsh meshes of the axisymmetric half model.

Coordinates are :math:`(r, z)` with :math:`z` along the line of centres and
:math:`z = 0` the mid-plane of the gap.  The upper sphere has its centre at
:math:`z_c = R_p + L_c/2`; by the mirror symmetry about the mid-plane only the
half-sphere facing the gap (:math:`z \le z_c`) and the half of the bond with
:math:`z \ge 0` are meshed.  The bond is the cylinder :math:`r \le R_b` between
the mid-plane and the sphere surface

.. math::  z_s(r) = z_c - \sqrt{R_p^2 - r^2},

so its local (half) thickness is :math:`t(r) = z_s(r)`, equal to :math:`L_c/2`
on the axis.  Points (units of :math:`R_p`)::

    O (0, zc) ---------------- loaded ---------------- E (1, zc)
    |                                                  /
    axis          sphere                         free /
    |                                                /
    D (0, Lc/2) ~~~~~~~ interface ~~~~~~~ C (lambda, zs(lambda))
    |            bond                     |
    axis                                  bond_free
    |                                     |
    A (0, 0) ---------- midplane -------- B (lambda, 0)

At :math:`\lambda = 1`, C coincides with E and the bond ends in a zero-angle
sliver between the sphere and the cylinder wall (a triangle there that its
curved edge inverts is made straight-sided, and so is one whose Jacobian
vanishes at the cusp: :func:`straighten_degenerate`).  C is a bimaterial corner
(a stress singularity), so element sizes are graded toward it; in the bond and
the sphere next to it sizes follow the local bond thickness, so thin gaps mesh
with several elements across.

**A thin bond's structured layer.** Where the bond is thin
(:meth:`~bondcontact.fem.sizing.MeshSizes.layer_split`: from the axis to a
radius ``r1``, short of its edge by a few local thicknesses) it is meshed as
columns between the mid-plane and the interface, ``ceil(across_layer/s)``
rows of right triangles across the half-thickness, each column as wide as
the size law puts nodes along the interface there (``sqrt(2 t)/2`` at
``s = 1``: the length over which the thickness changes by its own size,
:func:`layer_columns`).  Elements the size of the local half-thickness all
along a thin bond made the element count grow as ``1/s**2`` times the
bond's aspect ratio; the columns keep the thickness resolved, as before, and
are as long along r as the solution's variation there allows.  The part
beyond ``r1`` (toward the corner) is meshed as before.  The forces agree
with the isotropic layer's within their estimates (tests/test_layer_mesh.py);
``MeshSizes(layer_columns=False)`` is that layer.

Named groups (scikit-fem's subdomains and boundaries, from the gmsh entities by tag; no gmsh physical groups,
which meshing does not read): surfaces ``sphere`` and ``bond``; curves ``loaded``,
``midplane``, ``axis``, ``free`` (sphere surface outside the bond),
``bond_free`` (the bond's lateral surface) and ``interface``.  The solver finds
every boundary by these names and never tests coordinates.

All sizes are in units of :math:`R_p` and scale with ``mesh_scale``; the floor
at the corner scales with ``mesh_scale**4`` so that refinement also strengthens
the grading (needed for the full convergence rate at a singular corner).  The
law is :class:`bondcontact.fem.sizing.MeshSizes` (any law of that module can be
given), evaluated by gmsh itself as a background field.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np

from ..case import PARAMETERS, BondedPair, ParameterError, check
from .mesher import MeshError, gmsh_session, intorder, min_jacobians, to_skfem, to_skfem_p2
from .sizing import PAPER_SIZES, MeshSizes, evaluate, set_background
from .sizing import Geometry as _Geometry

__all__ = ["MeshSizes", "PAPER_SIZES", "AxisymmetricMesh", "mesh_half_model", "size_law", "straighten_inverted",
           "straighten_and_measure",
           "straighten_degenerate", "set_meshing_options",
           "to_skfem", "MIN_GAP_RATIO", "KERNELS", "KERNEL", "check_kernel", "cad_kernel",
           "MIN_BOND_RADIUS_RATIO", "MAX_MESH_SCALE", "check_geometry", "layer_columns", "layer_rows",
           "column_edges"]

#: Smallest gap and bond radius the meshes are verified on (tests/test_extremes.py).
MIN_GAP_RATIO = 1e-4
MIN_BOND_RADIUS_RATIO = 1e-3
#: Coarsest mesh scale (the range is PARAMETERS["mesh_scale"], written once in bondcontact.case).
MAX_MESH_SCALE = PARAMETERS["mesh_scale"].hi


#: gmsh's tolerance on the integral of 1/size along a curve, which places the curves' nodes (its default,
#: 1e-9, took 20,000-37,000 evaluations of the size law per mesh, 30 % of a case; 1e-5 takes about 2,000
#: and moves nodes by about 1e-5 Rp where the triangulation is the same; the 48 paper cases and the
#: extremes panel keep their forces within their estimates: benchmarks/compare_forces.py).  The full pair's
#: mesher (mesh2d_pair) uses it too since f150375 (before, gmsh's 1e-9 made its meshes 2-3x dearer:
#: benchmarks/bench_pair_mesh.py).
LC_INTEGRATION_PRECISION = 1e-5


def set_meshing_options(gmsh, element_order: int) -> None:
    """The 2D meshers' gmsh options, beside the size law's (:func:`~bondcontact.fem.sizing.set_background`):
    the half model's and the full pair's (:mod:`bondcontact.fem.mesh2d_pair`) in one place, so that they
    cannot drift apart (until f150375 the full pair lacked the curve tolerance)."""
    for name, value in (("Mesh.LcIntegrationPrecision", LC_INTEGRATION_PRECISION),
                        ("Mesh.Algorithm", 6),  # Frontal-Delaunay
                        ("Mesh.ElementOrder", element_order),
                        ("Mesh.SecondOrderLinear", 0),  # mid-nodes on the arcs
                        ("Mesh.HighOrderOptimize", 0)):
        gmsh.option.setNumber(name, value)


#: gmsh's CAD kernels that can build the meridian: its built-in one ("geo") and OpenCASCADE ("occ").
KERNELS = ("geo", "occ")
#: The kernel the 2D meshers use unless told: gmsh's built-in one. It meshes this meridian 2.4-3x faster than
#: OpenCASCADE (whose plane faces cost ~15 ms of fixed overhead per mesh in gmsh's 2D meshing; one case at
#: rtol 1e-3: 0.075 s of CPU against 0.113 s; benchmarks/bench_goals.py prints both kernels side by side), and
#: the forces of the two agree within their estimates on the 48 paper cases and the extremes panel
#: (benchmarks/compare_forces.py --kernels occ,geo). OpenCASCADE stays available (``kernel="occ"``).
KERNEL = "geo"


def check_kernel(kernel: str | None) -> str:
    """``kernel``, or :data:`KERNEL` if None; a :class:`ParameterError` naming the allowed ones otherwise."""
    kernel = KERNEL if kernel is None else kernel
    if kernel not in KERNELS:
        raise ParameterError(f"kernel must be one of {', '.join(KERNELS)}, got {kernel!r}")
    return kernel


def cad_kernel(gmsh, kernel: str):
    """gmsh's API of ``kernel`` (``gmsh.model.geo`` or ``gmsh.model.occ``): both take the same calls here."""
    return gmsh.model.geo if kernel == "geo" else gmsh.model.occ


@dataclass
class AxisymmetricMesh:
    """A scikit-fem mesh with named subdomains and boundaries, in metres."""

    mesh: object  # skfem MeshTri1 or MeshTri2
    element_order: int
    mesh_scale: float
    min_scaled_jacobian: float
    meshing_time_s: float
    counts: dict = field(default_factory=dict)


def size_law(sizes: MeshSizes, lam: float, gap: float, mesh_scale: float, grade_loaded_edge: bool = False,
             r: str = "x", z: str = "y", layer_split: float = 0.0) -> str:
    """The half model's target element size for one sphere as a gmsh formula, all in units of its radius.

    The sphere has radius 1 and its centre at ``(0, 1 + gap/2)``, the bond
    radius ``lam`` and the gap's middle at ``z = 0``; ``r`` and ``z`` are the
    formulas of those coordinates, so the full-pair mesher
    (:mod:`bondcontact.fem.mesh2d_pair`) applies it to each sphere in its frame.
    """
    geo = _Geometry(lam, gap, grade_loaded_edge)
    if layer_split > 0.0:
        return sizes.expression(geo, mesh_scale, r=r, z=z, layer_split=layer_split)
    return sizes.expression(geo, mesh_scale, r=r, z=z)


def layer_columns(sizes: MeshSizes, geo: _Geometry, mesh_scale: float) -> tuple[np.ndarray, int] | None:
    """``(r_k, rows)``: the structured layer's column edges from the axis to its end, and its rows; None if none.

    The end is :meth:`MeshSizes.layer_split`; the columns are spaced as the
    size law puts nodes along the interface there (its value integrated as
    gmsh integrates it along a curve: ``round(integral dr/h)`` elements,
    equidistributed), so the sphere's elements meet them at their own size;
    ``rows = ceil(across_layer / mesh_scale)`` across the half-thickness.
    """
    r1 = sizes.layer_split(geo) if isinstance(sizes, MeshSizes) else 0.0
    if r1 <= 0.0:
        return None
    law = sizes.expression(geo, mesh_scale, r="x", z="y", layer_split=r1)
    return column_edges(r1, [(law, lambda r: sizes.thickness(geo, r))]), layer_rows(sizes, mesh_scale)


def layer_rows(sizes: MeshSizes, mesh_scale: float) -> int:
    """Rows of the structured layer across one sphere's half of the bond: ``ceil(across_layer / mesh_scale)``."""
    return max(1, math.ceil(sizes.across_layer / mesh_scale - 1e-9))


def column_edges(r1: float, sides) -> np.ndarray:
    """The columns' edges on ``[0, r1]``: where gmsh would put a curve's nodes under the least of ``sides``' sizes.

    ``sides`` holds ``(formula, z_of_r)``: a size law (gmsh formula in x, y)
    and the height of the interface it is evaluated on.  The size is
    integrated as gmsh integrates it along a curve (``round(integral dr/h)``
    elements, equidistributed).
    """
    r = np.linspace(0.0, r1, 2001)
    h = np.min([evaluate(law, r, z_of(r)) for law, z_of in sides], axis=0)
    inv = 1.0 / h
    count = np.concatenate([[0.0], np.cumsum(0.5 * (inv[1:] + inv[:-1]) * np.diff(r))])
    n = max(1, round(count[-1]))
    r_k = np.interp(np.linspace(0.0, count[-1], n + 1), count, r)
    r_k[0], r_k[-1] = 0.0, r1
    return r_k


def check_geometry(case: BondedPair) -> None:
    """Refuse a case whose gap or bond radius is below what the meshes are verified on, or an unequal pair.

    The half model is the mirror-symmetric equal pair; an unequal pair needs the
    full model (:mod:`bondcontact.fem.mesh2d_pair`).
    """
    if not case.symmetric:
        raise ParameterError(
            f"the half model assumes two equal spheres (mirror symmetry about the gap's middle), got {case.label()}; "
            "the full-pair model (model 'axisymmetric_pair', or 'auto') meshes both spheres"
        )
    if case.gap_ratio < MIN_GAP_RATIO:
        raise ParameterError(
            f"gap_ratio = {case.gap_ratio:g}: the finite-element models need Lc/Rp >= {MIN_GAP_RATIO:g} "
            "(at Lc = 0 the bond has zero thickness on the axis and the spheres touch at a point)"
        )
    if case.bond_radius_ratio < MIN_BOND_RADIUS_RATIO:
        raise ParameterError(
            f"bond_radius_ratio = {case.bond_radius_ratio:g}: the finite-element models need "
            f"Rb/Rp >= {MIN_BOND_RADIUS_RATIO:g}"
        )


def fillet_points(case: BondedPair, fillet_ratio: float) -> tuple[tuple[float, float], tuple[float, float],
                                                                   tuple[float, float]]:
    r"""The meniscus (fillet) at the bond's edge: its centre, its foot on the bond's side and its foot on the sphere.

    A circle of radius :math:`\rho` = ``fillet_ratio`` (units of Rp) tangent
    to the bond's lateral surface :math:`r = R_b` and, from outside, to the
    sphere: centre :math:`(R_b + \rho, z_f)` with
    :math:`z_c - z_f = \sqrt{(1 + \rho)^2 - (R_b + \rho)^2}`.  The cement
    between the two feet, the arc and the sphere is added to the bond, which
    then meets the sphere tangentially (a wetting meniscus) instead of at the
    bimaterial corner C.  Returns (centre, foot on r = Rb, foot on the sphere)
    in units of Rp; raises :class:`ParameterError` unless the fillet fits in
    the half bond (its foot above the mid-plane) and the bond has a lateral
    surface (Rb < Rp).
    """
    lam, zc, rho = case.bond_radius_ratio, 1.0 + 0.5 * case.gap_ratio, check("fillet_ratio", fillet_ratio)
    if rho == 0.0:
        raise ParameterError("fillet_ratio = 0 is the sharp edge: there is no fillet to place")
    if lam >= 1.0:
        raise ParameterError(f"fillet_ratio = {rho:g}: a bond with Rb/Rp = 1 has no edge to fillet ({case.label()})")
    zf = zc - math.sqrt((1.0 + rho) ** 2 - (lam + rho) ** 2)
    largest = (zc**2 - 1.0 + lam**2) / (2.0 * (1.0 - lam))  # the fillet whose foot reaches the mid-plane
    if zf <= 0.0:
        raise ParameterError(f"fillet_ratio = {rho:g} does not fit in the half bond of {case.label()}: it must be "
                             f"below {largest:.4g} (its foot on the bond's side reaches the mid-plane there)")
    d = math.hypot(lam + rho, zc - zf)  # = 1 + rho
    return (lam + rho, zf), (lam, zf), ((lam + rho) / d, zc - (zc - zf) / d)


def mesh_half_model(
    case: BondedPair,
    mesh_scale: float = 1.0,
    element_order: int = 2,
    sizes: MeshSizes = MeshSizes(),
    grade_loaded_edge: bool = False,
    fillet_ratio: float = 0.0,
    kernel: str | None = None,
) -> AxisymmetricMesh:
    """Mesh the axisymmetric half model of ``case`` with gmsh (its built-in CAD kernel unless ``kernel="occ"``).

    ``fillet_ratio > 0`` rounds the bond's edge with a meniscus of that
    radius (units of Rp, :func:`fillet_points`); 0, the default, is the
    paper's sharp cylinder and exactly the mesh without the option.
    Deterministic: the same arguments give the same mesh.  Raises
    :class:`MeshError` if gmsh fails or any element has a non-positive
    Jacobian (gmsh's scaled Jacobian, sampled over the curved element).
    ``kernel`` is the CAD kernel that builds the meridian (:data:`KERNELS`;
    default :data:`KERNEL`): both give the same curves and groups; each places
    the nodes along the curves by its own parametrisation, so the
    triangulations differ and the forces agree within their estimates
    (tests/test_kernel.py, benchmarks/compare_forces.py).
    """
    import time

    check_geometry(case)
    kernel = check_kernel(kernel)
    fillet = fillet_points(case, fillet_ratio) if fillet_ratio != 0.0 else None
    if element_order not in (1, 2):
        raise ParameterError(f"element_order must be 1 or 2, got {element_order!r}")
    mesh_scale = check("mesh_scale", mesh_scale)
    geo = _Geometry(case.bond_radius_ratio, case.gap_ratio, grade_loaded_edge)
    full = case.bond_radius_ratio >= 1.0
    cusp = 0
    t0 = time.perf_counter()
    try:
        with gmsh_session("half_model") as gmsh:
            cad = cad_kernel(gmsh, kernel)
            zc = geo.zc
            A = cad.addPoint(0.0, 0.0, 0.0)
            B = cad.addPoint(geo.lam, 0.0, 0.0)
            C = cad.addPoint(geo.cx, geo.cy, 0.0) if not (full or fillet) else None
            D = cad.addPoint(0.0, 0.5 * geo.gap, 0.0)
            E = cad.addPoint(1.0, zc, 0.0)
            O = cad.addPoint(0.0, zc, 0.0)
            if full:
                C = E
            # the structured part of a thin bond, 0 <= r <= r1: columns at r_k between the mid-plane and the interface
            columns = layer_columns(sizes, geo, mesh_scale)
            inner, cols_mid, cols_int, split = [], [], [], None
            if columns is not None:
                r_k, rows = columns
                r1 = float(r_k[-1])
                mid_pts = [A] + [cad.addPoint(float(x), 0.0, 0.0) for x in r_k[1:]]
                int_pts = [D] + [cad.addPoint(float(x), float(zc - math.sqrt(1.0 - x * x)), 0.0) for x in r_k[1:]]
                cols_mid = [cad.addLine(a, b) for a, b in itertools.pairwise(mid_pts)]
                cols_int = [cad.addCircleArc(a, O, b) for a, b in itertools.pairwise(int_pts)]
                B1, C1 = mid_pts[-1], int_pts[-1]
                split = cad.addLine(B1, C1)
                midplane = cad.addLine(B1, B)
            else:
                midplane = cad.addLine(A, B)
            if fillet:  # the meniscus: B -> foot on r = Rb -> arc -> foot on the sphere, which replaces C
                Q, F_, C = (cad.addPoint(*xy, 0.0) for xy in fillet)
                bond_free = [cad.addLine(B, F_), cad.addCircleArc(F_, Q, C)]
                if cad is gmsh.model.occ:  # the arc's centre only builds the arc (the geo kernel's arc keeps it)
                    cad.remove([(0, Q)])
            else:
                bond_free = [cad.addLine(B, C)]
            interface = cad.addCircleArc(C1 if split else D, O, C)
            axis_bond = cad.addLine(D, A)
            loaded = cad.addLine(E, O)
            axis_sphere = cad.addLine(O, D)
            free = None if full else cad.addCircleArc(C, O, E)
            # every loop counter-clockwise in (r, z), each curve signed by its direction along the loop
            if split:
                inner_loop = cad.addCurveLoop([*cols_mid, split, *[-c for c in reversed(cols_int)], axis_bond])
                inner = [cad.addPlaneSurface([inner_loop])]
                bond_loop = cad.addCurveLoop([midplane, *bond_free, -interface, -split])
            else:
                bond_loop = cad.addCurveLoop([midplane, *bond_free, -interface, axis_bond])
            sphere_curves = [*cols_int, interface] + ([free] if free else []) + [loaded, axis_sphere]
            sphere_loop = cad.addCurveLoop(sphere_curves)
            bond = cad.addPlaneSurface([bond_loop])
            sphere = cad.addPlaneSurface([sphere_loop])
            cad.synchronize()
            if split:  # one element per column along r, ``rows`` across the half-thickness
                for c in cols_mid + cols_int:
                    gmsh.model.mesh.setTransfiniteCurve(c, 2)
                for c in (split, axis_bond):
                    gmsh.model.mesh.setTransfiniteCurve(c, rows + 1)
                gmsh.model.mesh.setTransfiniteSurface(inner[0], "Alternate", [A, B1, C1, D])

            groups = {
                (2, "sphere"): [sphere], (2, "bond"): [*inner, bond],
                (1, "loaded"): [loaded], (1, "midplane"): [*cols_mid, midplane],
                (1, "axis"): [axis_bond, axis_sphere], (1, "interface"): [*cols_int, interface],
                (1, "bond_free"): bond_free,
            }
            if free:
                groups[(1, "free")] = [free]
            split_at = {} if columns is None else {"layer_split": r1}  # only MeshSizes has a structured layer
            set_background(gmsh, sizes.expression(geo, mesh_scale, r="x", z="y", **split_at))
            own_p2 = element_order == 2 and kernel == "geo"  # the mid-edge nodes placed here (to_skfem_p2)
            set_meshing_options(gmsh, 1 if own_p2 else element_order)
            gmsh.model.mesh.generate(2)
            if own_p2:
                arcs = {tag: (0.0, zc, 1.0) for tag in [*cols_int, interface] + ([free] if free else [])}
                if fillet:
                    arcs[bond_free[1]] = (*fillet[0], fillet_ratio)
                mesh, quality, straightened = to_skfem_p2(gmsh, groups, arcs, case.particle_radius)
            else:
                fetched: dict = {}
                straightened, quality = (straighten_and_measure(gmsh, [sphere, bond, *inner], elements=fetched)
                                         if element_order == 2 else (0, None))
                mesh, quality = to_skfem(gmsh, groups, element_order, case.particle_radius, quality, fetched)
        if element_order == 2 and full:  # only the zero-angle cusp makes a Jacobian vanish at a vertex
            mesh, cusp = straighten_degenerate(mesh)
    except ParameterError:
        raise
    except Exception as exc:  # gmsh raises plain Exceptions
        raise MeshError(f"gmsh failed to mesh the half model for {case.label()}, mesh_scale={mesh_scale:g}: {exc}") from exc
    if quality <= 0.0:
        raise MeshError(
            f"non-positive element Jacobian (min scaled Jacobian {quality:.3g}) for {case.label()}, "
            f"mesh_scale={mesh_scale:g}"
        )
    counts = {"elements": int(mesh.t.shape[1]), "nodes": int(mesh.doflocs.shape[1]), "straightened": straightened,
              "cusp_straightened": cusp}
    return AxisymmetricMesh(mesh, element_order, mesh_scale, quality, time.perf_counter() - t0, counts)


def make_affine(gmsh, elements) -> int:
    """Move the mid-edge nodes of each 6-node triangle (rows of its 6 gmsh node tags) to its chords' midpoints."""
    for nodes in elements:
        corners = [np.asarray(gmsh.model.mesh.getNode(int(n))[0]) for n in nodes[:3]]
        for k, (i, j) in enumerate(((0, 1), (1, 2), (2, 0))):  # gmsh's order of the mid-edge nodes
            parametric = gmsh.model.mesh.getNode(int(nodes[3 + k]))[1]
            gmsh.model.mesh.setNode(int(nodes[3 + k]), list(0.5 * (corners[i] + corners[j])), list(parametric))
    return len(elements)


def straighten_inverted(gmsh, surfaces, passes: int = 3) -> int:
    """Make the edges of every 6-node triangle with a non-positive Jacobian straight; return how many.

    At lambda = 1 the bond's sliver at the equator gets thinner than the sagitta
    of an arc edge a few 1e-3 Rp long, and gmsh sometimes closes it with a
    triangle whose curved edge bulges past its opposite vertex (it happens at
    some gaps and mesh scales, e.g. Lc/Rp = 0.5 at mesh scale 0.25). Moving
    that triangle's mid-edge nodes to the chord midpoints makes it affine, so
    its Jacobian is that of its (positively oriented) vertices; the interface
    moves by the sagitta (~1e-6 Rp) over that one edge. Meshes without an
    inverted element are not touched.
    """
    return straighten_and_measure(gmsh, surfaces, passes)[0]


def straighten_and_measure(gmsh, surfaces, passes: int = 3, elements: dict | None = None) -> tuple[int, float | None]:
    """``(count, quality)``: :func:`straighten_inverted`, and the least scaled Jacobian of the surfaces' 6-node
    triangles after it (None if its last pass still straightened some), which it has measured: what
    :func:`to_skfem` would measure again.  ``elements``, if given, receives each surface's ``(tags, nodes)`` of
    its 6-node triangles, which :func:`to_skfem` then need not ask gmsh for again (straightening moves nodes,
    not elements).  The qualities of all the surfaces are asked for at once (one call of gmsh's API, each
    ~40 us beside the Python around it)."""
    count = 0
    fetched = {tag: gmsh.model.mesh.getElementsByType(9, tag) for tag in surfaces}
    if elements is not None:
        elements.update(fetched)
    for _ in range(passes):
        quality = np.asarray(gmsh.model.mesh.getElementQualities(
            np.concatenate([etags for etags, _ in fetched.values()]), "minSJ"))
        nodes = np.concatenate([enodes.reshape(-1, 6) for _, enodes in fetched.values()])
        bad = list(nodes[np.flatnonzero(quality <= 0.0)])
        least = float(np.min(quality)) if quality.size else math.inf
        if not bad:
            return count, least
        count += make_affine(gmsh, bad)
    return count, None


def straighten_degenerate(mesh, passes: int = 3) -> tuple[object, int]:
    r"""``(mesh, count)``: ``mesh`` with every 6-node triangle whose Jacobian is not positive made straight-sided.

    At lambda = 1 the bond ends at the equator E in a zero-angle cusp between
    the sphere and the cylinder wall, both vertical there.  A 6-node triangle
    with its vertex at E and its edges on the two has, its interface edge
    interpolated quadratically through three points of the circle, an angle at
    E of about :math:`\theta^3/32` (:math:`\theta` the arc that edge spans):
    on fine levels its Jacobian at E is at round-off and can come out zero or
    negative, which gmsh's sampled quality does not see (Rb/Rp = 1,
    Lc/Rp = 0.001 at mesh scale 0.125 with the loaded section's grading,
    the built-in kernel's mid-edge nodes placed by
    :func:`~bondcontact.fem.mesher.to_skfem_p2`; Lc/Rp = 0.5 at 0.03125 when
    gmsh placed them, at 0.015625 with OpenCASCADE).  The Jacobian is evaluated as the solver checks it
    (:func:`~bondcontact.fem.mesher.min_jacobians` at the nodes and the
    quadrature points); such a triangle's mid-edge nodes (and so its
    neighbours' on those edges) are moved to the chords' midpoints, as
    :func:`straighten_inverted` does, which makes its angle at E the chord's,
    about :math:`\theta/2`.  A mesh without such a triangle is returned as it is.
    """
    from dataclasses import replace

    count = 0
    for _ in range(passes):
        bad = np.flatnonzero(~(min_jacobians(mesh, intorder(2)) > 0.0))
        if bad.size == 0:
            break
        edges = np.unique(mesh.t2f[:, bad])
        doflocs = mesh.doflocs.copy()
        doflocs[:, mesh.nvertices + edges] = 0.5 * (mesh.p[:, mesh.facets[0, edges]] + mesh.p[:, mesh.facets[1, edges]])
        mesh = replace(mesh, doflocs=doflocs)
        count += bad.size
    return mesh, count
