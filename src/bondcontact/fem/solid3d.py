r"""Three-dimensional model of two bonded spheres: the paper's ANSYS set-up in gmsh and scikit-fem.

One eighth of the body (:mod:`bondcontact.fem.mesh3d`), boundary conditions
all on named gmsh physical groups:

=============  ================================================================
``loaded``     equatorial disc ``z = z_c``: ``u_z = -u`` (``u = h/2``); ``u_x``,
               ``u_y`` free (``loaded_section="free"``) or zero (``"clamped"``)
``midplane``   bond bottom ``z = 0``: ``u_z = 0``
``sym_x``      ``x = 0``: ``u_x = 0``
``sym_y``      ``y = 0``: ``u_y = 0``
``free``       sphere surface for ``r > Rb`` and the bond's lateral surface
=============  ================================================================

The force of the whole body is four times the eighth model's reaction on the
loaded section.

The other loads (:data:`~bondcontact.fem.result.LOADS`) use the same mesh,
with the symmetry each allows on each plane (the derivations are those of
:mod:`bondcontact.fem.fourier`; symmetric plane: normal displacement zero,
antisymmetric plane: in-plane displacements zero):

=========  =====================  =====================  ===================  ==============================
load       ``sym_x`` (x = 0)      ``sym_y`` (y = 0)      ``midplane``         ``loaded`` (unit motion)
=========  =====================  =====================  ===================  ==============================
torsion    antisym: u_y = u_z = 0  antisym: u_x = u_z = 0  u_x = u_y = 0        u = (-y, x) phi; u_z free/0
bending    antisym: u_y = u_z = 0  sym: u_y = 0          sym: u_z = 0         u_z = -x w; u_x, u_y free/0
shear      antisym: u_y = u_z = 0  sym: u_y = 0          C2: u_x = u_y = 0    u_x = t, u_y = 0, u_z = -x w
=========  =====================  =====================  ===================  ==============================

Bending with free in-plane components has one rigid mode (a translation along
x), pinned at the origin node; shear holds the rotation (w = 0) for ks and
solves the common rotation of the pair (t = 0, w = 1) for the lateral matrix.
Generalised forces are four times the eighth's work-conjugate reactions.

The quarter of the full pair (``pair=True``, model ``3d_pair``: planes x = 0
and y = 0 only, no mid-plane) has the same plane conditions, and both sections
``loaded_i``, ``loaded_j`` moved by the rigid motions of
:mod:`bondcontact.fem.fourier_pair` about their own centres
(:func:`load_constraints_pair`); its stiffnesses, lateral matrix and checks
are read as that module's.  Elements are 10-node (isoparametric, curved) tetrahedra as in
the paper, or 4-node ones; the linear system is solved by
:func:`bondcontact.fem.linalg.solve_constrained_many` (one factorisation for every motion of a level).  :func:`solve` refines with
the one loop of :mod:`bondcontact.fem.refinement`.
"""

from __future__ import annotations

import time

import numpy as np
import scipy.sparse as sp
from skfem import Basis, ElementTetP1, ElementTetP2, ElementVector
from skfem.models.elasticity import lame_parameters

from ..case import BondedPair, ParameterError, check
from .linalg import DIRECT_MAX_DOFS, peak_rss_mb, single_threaded_blas, solve_constrained, solve_constrained_many
from .mesh3d import (DEFAULT_SIZES, INTORDER, MAX_MESH_SCALE, build_mesh, build_pair_mesh, check_mesh_options,
                     rim_graded)
from .sizing import PAPER_SIZES, SizeLaw  # noqa: F401  (PAPER_SIZES: the paper's recipe, for callers)
from .mesher import check_jacobians
from .refinement import Budget, conclude, refine
from .result import LOADED_SECTIONS, LOADS, FEResult, Level, check_choice

__all__ = ["REFINEMENT_RATIO", "MAX_DOFS", "MAX_LEVELS", "vector_basis", "subdomain_materials", "element_stiffness",
           "assemble_stiffness", "load_sizes", "load_constraints",
           "load_constraints_pair",
           "solve_level", "solve", "solve_level_pair",
           "solve_pair"]

#: Refinement ratio between successive mesh levels of :func:`solve` (element size ratio).
REFINEMENT_RATIO = 1.5

#: Budget of :func:`solve`: refinement stops before a level of more than
#: ``MAX_DOFS`` dofs or beyond ``MAX_LEVELS`` levels.  For scale: the paper's
#: mesh recipe, 1.84M P2 dofs, took 25 min (16 of them assembling) and 10.1 GB
#: on this project's 2-core machine (benchmarks/bench_solid3d.py --paper); a
#: 785k-dof level of this project's meshes took 4 min and 4.4 GB.
MAX_DOFS = 1_000_000
MAX_LEVELS = 6


def vector_basis(mesh, element_order: int, elements=None):
    elem = ElementTetP2() if element_order == 2 else ElementTetP1()
    return Basis(mesh, ElementVector(elem), elements=elements, intorder=INTORDER[element_order])


#: Elements assembled at a time: a chunk holds (local dofs)^2 element-matrix entries and COO triplets per
#: element (900 for P2, about 0.4 GB for 20k elements with their temporaries), so chunks bound the
#: assembly's peak memory at any mesh size.
ASSEMBLY_CHUNK = 20_000


def subdomain_materials(case: BondedPair, pair: bool) -> dict[str, tuple[float, float]]:
    """``(E, nu)`` per subdomain: of the one-eighth model, or of the full pair's quarter (``pair``)."""
    if pair:
        from .axisymmetric_pair import materials

        return materials(case)
    return {"sphere": (case.Ep, case.poisson), "bond": (case.Eb, case.poisson_bond)}


def element_stiffness(basis, lam: float, mu: float) -> np.ndarray:
    """Element matrices (nel, 3m, 3m) of isotropic elasticity with Lame constants ``lam``, ``mu`` on a scalar
    ``basis`` of m functions per element, local dof ``3 k + a`` the component a of function k (as scikit-fem's
    ``ElementVector`` numbers them).

    The form of scikit-fem's ``linear_elasticity``, lambda div u div v + 2 mu eps(u) : eps(v), for u = phi_k e_a,
    v = phi_l e_b is lambda M[k a, l b] + mu M[k b, l a] + mu delta_ab sum_c M[k c, l c] with M the quadrature
    of d_a phi_k d_b phi_l: one batched matrix product per element instead of scikit-fem's loop over pairs of
    vector basis functions (900 for P2).
    """
    g = np.stack([phi.grad for (phi,) in basis.basis])  # (m, 3, nel, nqp)
    m, _, nel, _ = g.shape
    gq = np.ascontiguousarray(g.reshape(3 * m, nel, -1).transpose(1, 2, 0))  # (nel, nqp, 3m): d_a phi_k at 3 k + a
    M = np.matmul((gq * basis.dx[:, :, None]).transpose(0, 2, 1), gq).reshape(nel, m, 3, m, 3)
    K = lam * M + mu * M.transpose(0, 1, 4, 3, 2)
    K += mu * np.einsum("ekclc->ekl", M)[:, :, None, :, None] * np.eye(3)[None, None, :, None, :]
    return K.reshape(nel, 3 * m, 3 * m)


def assemble_stiffness(mesh, materials: dict[str, tuple[float, float]], element_order: int, basis=None):
    """Global stiffness matrix (CSR): :func:`element_stiffness` per material subdomain on the scalar basis of
    ``mesh`` (scikit-fem's shape functions, isoparametric mapping and quadrature), summed in chunks of
    :data:`ASSEMBLY_CHUNK` elements as scikit-fem's ``asm`` sums them; the dofs are those of the vector
    ``basis`` (:func:`vector_basis`).  The same matrix as ``asm(linear_elasticity(...), basis)`` to round-off
    (``tests/test_solid3d.py``), 2-4 times faster.
    """
    basis = vector_basis(mesh, element_order) if basis is None else basis
    scalar = ElementTetP2() if element_order == 2 else ElementTetP1()
    parts = []
    for name, (E, nu) in materials.items():
        lam, mu = lame_parameters(E, nu)
        elements = mesh.subdomains[name]
        for start in range(0, elements.size, ASSEMBLY_CHUNK):
            chunk = elements[start : start + ASSEMBLY_CHUNK]
            Ke = element_stiffness(Basis(mesh, scalar, elements=chunk, intorder=INTORDER[element_order]), lam, mu)
            dofs = basis.element_dofs[:, chunk].T.astype(np.int32)
            rows = np.broadcast_to(dofs[:, :, None], Ke.shape).ravel()
            cols = np.broadcast_to(dofs[:, None, :], Ke.shape).ravel()
            parts.append(sp.coo_matrix((Ke.ravel(), (rows, cols)), shape=(basis.N, basis.N)).tocsr())
    while len(parts) > 1:  # pairwise sums keep every addition balanced
        parts = [parts[i] + parts[i + 1] if i + 1 < len(parts) else parts[i] for i in range(0, len(parts), 2)]
    return parts[0]


def _assembled(mesh, case: BondedPair, element_order: int, pair: bool = False):
    """``(K, basis, least Jacobian determinant)`` of ``mesh`` (refused if an element is inverted)."""
    min_jacobian = check_jacobians(mesh, INTORDER[element_order], label="3D mesh")
    basis = vector_basis(mesh, element_order)
    return assemble_stiffness(mesh, subdomain_materials(case, pair), element_order, basis), basis, min_jacobian


def _dirichlet(basis, loaded_section: str, pair: bool = False) -> tuple[np.ndarray, dict]:
    """Prescribed dofs, all from the physical groups: (all of them, {prescribed u_z dofs: their sign}).

    One-eighth model: u_z = -u on ``loaded``, 0 on ``midplane`` (sign 0).
    Full pair's quarter: u_z = +u on ``loaded_i``, -u on ``loaded_j``.
    """
    sections = {"loaded_i": 1.0, "loaded_j": -1.0} if pair else {"loaded": -1.0}
    z = {name: basis.get_dofs(name).all("u^3") for name in sections}
    D = [*z.values(), basis.get_dofs("sym_x").all("u^1"), basis.get_dofs("sym_y").all("u^2")]
    if not pair:
        z["midplane"] = basis.get_dofs("midplane").all("u^3")
        sections["midplane"] = 0.0
        D.append(z["midplane"])
    if loaded_section == "clamped":
        D += [basis.get_dofs(name).all(c) for name in sections if name.startswith("loaded") for c in ("u^1", "u^2")]
    return np.unique(np.concatenate(D)), {name: (z[name], sign) for name, sign in sections.items()}


def _solve_mesh(mesh, case: BondedPair, element_order: int, loaded_section: str, solver_tol: float,
                direct_max_dofs: int, pair: bool = False):
    """Assemble and solve on ``mesh``; the force is four times the eighth's (or the quarter's) reaction.

    ``force`` is the reaction on ``loaded`` (``loaded_j`` for the pair) and
    ``midplane_force`` the independent one on ``midplane`` (``loaded_i``).
    """
    with single_threaded_blas():
        t0 = time.perf_counter()
        K, basis, min_jacobian = _assembled(mesh, case, element_order, pair)
        t1 = time.perf_counter()
        D, sections = _dirichlet(basis, loaded_section, pair)
        x = np.zeros(K.shape[0])
        for dofs, sign in sections.values():
            x[dofs] = sign * case.u
        x, info = solve_constrained(K, x, D, basis, case.Rp, solver_tol, direct_max_dofs)
        t2 = time.perf_counter()
    reaction = K @ x
    force, other = ("loaded_j", "loaded_i") if pair else ("loaded", "midplane")
    return {
        "force": 4.0 * abs(reaction[sections[force][0]].sum()),
        "midplane_force": 4.0 * abs(reaction[sections[other][0]].sum()),
        "ndofs": int(K.shape[0]),
        "x": x,
        "basis": basis,
        "solver": info,
        "t_assemble": t1 - t0,
        "t_solve": t2 - t1,
        "min_jacobian": min_jacobian,
    }


def load_sizes(sizes: SizeLaw, load: str, loaded_section: str) -> SizeLaw:
    """``sizes`` graded toward the loaded rim (:func:`~bondcontact.fem.mesh3d.rim_graded`) where the load needs it.

    Shear, and bending with a clamped section, prescribe the section's in-plane
    motion: a singular edge at the rim, graded as the axisymmetric meshes are.
    The normal load keeps its mesh.
    """
    if load == "shear" or (load == "bending" and loaded_section == "clamped"):
        return rim_graded(sizes)
    return sizes


def _components(basis):
    """``comps(group)``: the (u_x, u_y, u_z) dofs of a named boundary."""
    def comps(group):
        dofs = basis.get_dofs(group)
        return [dofs.all(f"u^{c}") for c in (1, 2, 3)]

    return comps


def _vector(basis):
    """``vector((dofs, values), ...)``: a full-length vector with those values on those dofs, zero elsewhere."""
    def vector(*parts):
        v = np.zeros(basis.N)
        for dofs, values in parts:
            v[dofs] = values
        return v

    return vector


def load_constraints(basis, problem: str, loaded_section: str = "free"):
    """Prescribed dofs and unit section motions of torsion and the two mode-1 classes (table above).

    Returns ``(D, motions, midplane)`` like :class:`bondcontact.fem.fourier.Constraints`.
    """
    from .fourier import CLASSES, Constraints

    check_choice("problem", problem, CLASSES)
    check_choice("loaded_section", loaded_section, LOADED_SECTIONS)
    x, y = basis.doflocs[0], basis.doflocs[1]

    comps, vector = _components(basis), _vector(basis)
    (L1, L2, L3), (M1, M2, M3), (X1, X2, X3), (Y1, Y2, _) = (comps(g) for g in ("loaded", "midplane", "sym_x",
                                                                                 "sym_y"))
    clamped = loaded_section == "clamped"
    if problem == "torsion":
        Y3 = basis.get_dofs("sym_y").all("u^3")
        fixed = [L1, L2, X2, X3, Y1, Y3, M1, M2] + ([L3] if clamped else [])
        motions = {"phi": vector((L1, -y[L1]), (L2, x[L2]))}
        midplane = {"phi": vector((M1, -y[M1]), (M2, x[M2]))}
    elif problem == "shear":
        fixed = [L1, L2, L3, X2, X3, Y2, M1, M2]
        motions = {"t": vector((L1, 1.0)), "w": vector((L3, -x[L3]))}
        midplane = {"t": vector((M1, 1.0))}
    else:
        fixed = [L3, X2, X3, Y2, M3]
        motions = {"w": vector((L3, -x[L3]))}
        midplane = {"w": vector((M3, -x[M3]))}
        if clamped:
            fixed += [L1, L2]
            motions = {"t": vector((L1, 1.0)), **motions}
        else:  # pin the rigid translation along x at the origin, the one node on the three planes
            pin = np.intersect1d(np.intersect1d(M1, X1), Y1)
            if pin.size != 1:
                raise ValueError(f"expected one node on the mid-plane and both symmetry planes, found {pin.size}")
            fixed.append(pin)
    return Constraints(np.unique(np.concatenate(fixed)), motions, midplane)


def load_constraints_pair(basis, problem: str, loaded_section: str = "free"):
    """Prescribed dofs and unit section motions of the full pair's quarter (symmetry planes x = 0, y = 0 only).

    ``problem`` is one of :data:`bondcontact.fem.fourier_pair.PROBLEMS`, with the motions of
    :data:`~bondcontact.fem.fourier_pair.MOTIONS` on ``loaded_i`` and ``loaded_j`` (each about its own
    centre; the sections pass through the centres) and the planes' conditions of the table above.
    ``lateral``: rigid sections; ``bending_free``: u_z prescribed, u_x, u_y free, the translation along x
    pinned at the centre of ``loaded_i`` (on both planes; its reaction is zero); torsion: u_z free or held.
    """
    from .fourier import Constraints
    from .fourier_pair import MOTIONS, PROBLEMS

    check_choice("problem", problem, PROBLEMS)
    check_choice("loaded_section", loaded_section, LOADED_SECTIONS)
    x, y = basis.doflocs[0], basis.doflocs[1]

    comps, vector = _components(basis), _vector(basis)
    (X1, X2, X3), (Y1, Y2, Y3) = comps("sym_x"), comps("sym_y")
    fixed, motions = [], {}
    if problem == "torsion":
        fixed += [X2, X3, Y1, Y3]
        for k in "ij":
            L1, L2, L3 = comps(f"loaded_{k}")
            fixed += [L1, L2] + ([L3] if loaded_section == "clamped" else [])
            motions[f"phi_{k}"] = vector((L1, -y[L1]), (L2, x[L2]))
    else:
        fixed += [X2, X3, Y2]
        for k in "ij":
            L1, L2, L3 = comps(f"loaded_{k}")
            fixed.append(L3)
            motions[f"w_{k}"] = vector((L3, -x[L3]))
            if problem == "lateral":
                fixed += [L1, L2]
                motions[f"t_{k}"] = vector((L1, 1.0))
        if problem == "bending_free":
            pin = np.intersect1d(np.intersect1d(comps("loaded_i")[0], X1), Y1)
            if pin.size != 1:
                raise ValueError(f"expected one node on loaded_i and both symmetry planes, found {pin.size}")
            fixed.append(pin)
    return Constraints(np.unique(np.concatenate(fixed)), {m: motions[m] for m in MOTIONS[problem]}, {})


def _solve_load_mesh(mesh, case: BondedPair, element_order: int, problem: str, loaded_section: str,
                     solver_tol: float, direct_max_dofs: int, pair: bool = False, combination=None) -> dict:
    """Solve one problem's unit section motions on ``mesh``; whole-body section forces (four eighths or quarters).

    ``pair``: ``problem`` is a full-pair problem (:func:`load_constraints_pair`) and ``forces`` is also
    returned as the matrix ``G`` in motion order.  ``combination`` (pair only): solve just that combination
    of the unit motions (one iterative solve instead of one per motion); ``G`` is then its column of forces.
    """
    with single_threaded_blas():
        t0 = time.perf_counter()
        K, basis, min_jacobian = _assembled(mesh, case, element_order, pair)
        t1 = time.perf_counter()
        c = (load_constraints_pair if pair else load_constraints)(basis, problem, loaded_section)
        forces, midplane, solver = {}, {}, {}
        solved = c.motions
        if combination is not None:
            solved = {"relative": sum(w * m for w, m in zip(combination, c.motions.values()))}
        xs = solve_constrained_many(K, [m.copy() for m in solved.values()], c.D, basis, case.Rp, solver_tol,
                                    direct_max_dofs)
        for j, (x, solver[j]) in zip(solved, xs):
            reaction = K @ x
            forces.update({(i, j): 4.0 * float(m @ reaction) for i, m in c.motions.items()})
            midplane.update({(i, j): 4.0 * float(m @ reaction) for i, m in c.midplane.items()})
        t2 = time.perf_counter()
    names = list(c.motions)
    G = np.array([[forces[(m, n)] for n in solved] for m in names])
    if combination is not None:
        G = G[:, 0]
    return {"forces": forces, "G": G, "midplane": midplane, "solver": solver, "ndofs": int(K.shape[0]),
            "t_assemble": t1 - t0, "t_solve": t2 - t1, "min_jacobian": min_jacobian}


def solve_level(
    case: BondedPair,
    mesh_scale: float = 1.0,
    element_order: int = 2,
    loaded_section: str = "free",
    sizes: SizeLaw = DEFAULT_SIZES,
    solver_tol: float = 1e-8,
    direct_max_dofs: int = DIRECT_MAX_DOFS,
    pair: bool = False,
    load: str = "normal",
) -> Level:
    """Mesh and solve one level; return its :class:`~bondcontact.fem.result.Level` (``info``: the solver's statistics).

    ``pair``: the quarter of the full pair (:func:`~bondcontact.fem.mesh3d.build_pair_mesh`) instead of the
    one-eighth model (every load; the lateral ones with :func:`load_constraints_pair`).  ``value`` is the normal force (N) for the normal load and the
    load's stiffness per unit relative motion for the others (with ``info["section_forces"]``, as
    :func:`bondcontact.fem.fourier.solve_level`).
    """
    check_choice("loaded_section", loaded_section, LOADED_SECTIONS)
    check_choice("load", load, LOADS)
    check_mesh_options(element_order, mesh_scale)
    sizes = load_sizes(sizes, load, loaded_section)
    t0 = time.perf_counter()
    mesh = (build_pair_mesh if pair else build_mesh)(case, mesh_scale, element_order, sizes)
    t_mesh = time.perf_counter() - t0
    if load != "normal" and pair:
        from .fourier_pair import problem_of, centres, relative_motion, stiffness_of

        problem = problem_of(load, loaded_section)
        out = _solve_load_mesh(mesh, case, element_order, problem, loaded_section, solver_tol, direct_max_dofs, True,
                               combination=relative_motion(load, problem))
        z_i, z_j = centres(case)
        value, check_value = stiffness_of(load, problem, out["G"], z_j - z_i)
        return Level(mesh_scale=float(mesh_scale), element_order=element_order, ndofs=out["ndofs"], value=value,
                     check_value=check_value, t_mesh_s=t_mesh, t_assemble_s=out["t_assemble"],
                     t_solve_s=out["t_solve"], peak_rss_mb=peak_rss_mb(),
                     info={"solver": out["solver"], "section_forces": {f"{problem} (relative motion)": out["G"].tolist()},
                           "nelements": int(mesh.t.shape[1]), "straightened": mesh.straightened,
                           "min_jacobian_determinant": out["min_jacobian"]})
    if load != "normal":
        from .fourier import level_info, own_force

        out = _solve_load_mesh(mesh, case, element_order, load, loaded_section, solver_tol, direct_max_dofs)
        value, check_value = own_force(load, out)
        return Level(mesh_scale=float(mesh_scale), element_order=element_order, ndofs=out["ndofs"], value=value,
                     check_value=check_value, t_mesh_s=t_mesh, t_assemble_s=out["t_assemble"],
                     t_solve_s=out["t_solve"], peak_rss_mb=peak_rss_mb(),
                     info={"solver": out["solver"], "section_forces": level_info({load: out}),
                           "nelements": int(mesh.t.shape[1]), "straightened": mesh.straightened,
                           "min_jacobian_determinant": out["min_jacobian"]})
    out = _solve_mesh(mesh, case, element_order, loaded_section, solver_tol, direct_max_dofs, pair)
    return Level(mesh_scale=float(mesh_scale), element_order=element_order, ndofs=out["ndofs"], value=out["force"],
                 check_value=out["midplane_force"], t_mesh_s=t_mesh,
                 t_assemble_s=out["t_assemble"], t_solve_s=out["t_solve"], peak_rss_mb=peak_rss_mb(),
                 info={**out["solver"], "nelements": int(mesh.t.shape[1]), "straightened": mesh.straightened,
                       "min_jacobian_determinant": out["min_jacobian"]})


def solve(
    case: BondedPair,
    rtol: float = 1e-3,
    loaded_section: str = "free",
    element_order: int = 2,
    mesh_scale: float | None = None,
    levels: int = 3,
    max_levels: int = MAX_LEVELS,
    max_dofs: int = MAX_DOFS,
    sizes: SizeLaw = DEFAULT_SIZES,
    solver_tol: float = 1e-8,
    direct_max_dofs: int = DIRECT_MAX_DOFS,
    allow_unconverged: bool = False,
    pair: bool = False,
    load: str = "normal",
) -> FEResult:
    """Solve ``case`` on the 3D one-eighth model, refining by :func:`~bondcontact.fem.refinement.refine`.

    For bending and shear the other mode-1 class is solved once more on the
    finest mesh to complete ``lateral_stiffness_matrix``, as in
    :func:`bondcontact.fem.fourier.solve`.

    The first ``levels`` (>= 3) levels end at ``mesh_scale`` (default 1.0),
    each coarser one :data:`REFINEMENT_RATIO` times the next; finer levels
    follow until the acceptance rule of every model holds, within ``max_levels``
    and ``max_dofs``; otherwise :class:`~bondcontact.fem.result.ConvergenceError`
    (or, with ``allow_unconverged=True``, the flagged result).
    """
    rtol = check("rtol", rtol)
    check_choice("loaded_section", loaded_section, LOADED_SECTIONS)
    check_choice("load", load, LOADS)
    finest = 1.0 if mesh_scale is None else float(mesh_scale)
    check_mesh_options(element_order, finest)
    if isinstance(levels, bool) or not isinstance(levels, int) or not 3 <= levels <= max_levels:
        raise ParameterError(f"levels must be an integer in [3, max_levels={max_levels}], got {levels!r}")
    coarsest = finest * REFINEMENT_RATIO ** (levels - 1)
    if coarsest > MAX_MESH_SCALE:
        raise ParameterError(
            f"the coarsest of {levels} levels ending at mesh_scale {finest:g} would be {coarsest:g} > "
            f"{MAX_MESH_SCALE:g}; lower mesh_scale or levels"
        )
    started = time.perf_counter(), time.process_time()
    ref = refine(
        lambda s: solve_level(case, s, element_order, loaded_section, sizes, solver_tol, direct_max_dofs, pair, load),
        coarsest, 1.0 / REFINEMENT_RATIO, rtol, Budget(max_levels, max_dofs), min_levels=levels,
    )
    label = case.label() if load == "normal" else f"{case.label()}, load={load}"
    result = conclude(ref, model="3d_pair" if pair else "3d", case=case, label=label, loaded_section=loaded_section,
                      started=started, allow_unconverged=allow_unconverged, load=load)
    if load in ("bending", "shear") and pair:
        from .fourier_pair import centres, lateral_summary

        finest_level = ref.levels[-1]
        mesh = build_pair_mesh(case, finest_level.mesh_scale, element_order, load_sizes(sizes, load, loaded_section))
        forces = {p: _solve_load_mesh(mesh, case, element_order, p, loaded_section, solver_tol, direct_max_dofs,
                                      True)["G"]
                  for p in (("lateral", "bending_free") if loaded_section == "free" else ("lateral",))}
        result.lateral_stiffness_matrix = {
            **lateral_summary(forces["lateral"], centres(case), forces.get("bending_free")),
            "refined": f"{load} (its estimated_rel_error); the other entries: one solve on the same finest mesh",
        }
        result.wall_time_s = time.perf_counter() - started[0]
        result.timings["cpu_s"] = time.process_time() - started[1]
    elif load in ("bending", "shear"):
        from .fourier import centre_height, lateral_summary

        finest_level = ref.levels[-1]
        other = "shear" if load == "bending" else "bending"
        mesh = build_mesh(case, finest_level.mesh_scale, element_order, load_sizes(sizes, load, loaded_section))
        forces = {p: {tuple(k.split(",")): v for k, v in f.items()}
                  for p, f in finest_level.info["section_forces"].items()}
        forces[other] = _solve_load_mesh(mesh, case, element_order, other, loaded_section, solver_tol,
                                         direct_max_dofs)["forces"]
        result.lateral_stiffness_matrix = {
            **lateral_summary(centre_height(case), forces["shear"], forces["bending"]),
            "refined": f"{load} (its estimated_rel_error); the {other} entries: one solve on the same finest mesh",
        }
        result.wall_time_s = time.perf_counter() - started[0]
        result.timings["cpu_s"] = time.process_time() - started[1]
    return result


def solve_level_pair(case: BondedPair, mesh_scale: float = 1.0, element_order: int = 2, loaded_section: str = "free",
                     **options) -> Level:
    """:func:`solve_level` on the quarter of the full pair (symmetry planes x = 0 and y = 0 only)."""
    return solve_level(case, mesh_scale, element_order, loaded_section, pair=True, **options)


def solve_pair(case: BondedPair, rtol: float = 1e-3, **options) -> FEResult:
    """:func:`solve` on the quarter of the full pair: any two spheres, sections moved by +-h/2."""
    return solve(case, rtol, pair=True, **options)
