r"""Fourier-mode axisymmetric elasticity: torsion (mode 0, :math:`u_\theta`), bending and shear (mode 1).

The body is axisymmetric, a load need not be.  A displacement field of one
Fourier mode :math:`n`,

.. math::  u_r = U_r(r,z)\cos n\theta,\quad u_z = U_z(r,z)\cos n\theta,\quad u_\theta = U_\theta(r,z)\sin n\theta,

has the strains (all :math:`\times\cos n\theta` except the last two,
:math:`\times\sin n\theta`)

.. math::  \varepsilon_{rr} = \partial_r U_r,\ \varepsilon_{zz} = \partial_z U_z,\
           \varepsilon_{\theta\theta} = (U_r + nU_\theta)/r,\ \gamma_{rz} = \partial_z U_r + \partial_r U_z,\
           \gamma_{r\theta} = \partial_r U_\theta - (U_\theta + nU_r)/r,\ \gamma_{\theta z} = \partial_z U_\theta - nU_z/r,

and the strain energy of the whole body of revolution is the meridian integral
of :math:`\tfrac12\sigma:\varepsilon` times :math:`2\pi r` (n = 0) or
:math:`\pi r` (n >= 1).  Two problems are solved on the meridian half model of
:mod:`bondcontact.fem.mesh2d` (the mesh of the normal load):

* **torsion**: mode 0 with :math:`U_\theta` alone (it decouples from
  :math:`U_r, U_z` in an isotropic body of revolution, so the section
  condition on those has no effect); weight :math:`2\pi r`;
* **mode 1** (bending and shear), weight :math:`\pi r`.  The element fields
  are :math:`a = (U_r - U_\theta)/2`, :math:`b = (U_r + U_\theta)/2` and
  :math:`U_z`: the same P2 space as :math:`(U_r, U_\theta, U_z)`, in which
  :math:`a` is the :math:`\theta`-mean of :math:`u_x` (a rigid translation
  :math:`\delta` along x is :math:`a = \delta, b = U_z = 0`) and the axis
  conditions are plain Dirichlet conditions.

**Axis conditions** (regularity at r = 0: a smooth Cartesian field has one
value on the axis, whatever :math:`\theta`).  Mode 0: :math:`U_r = U_\theta =
0`.  Mode 1: :math:`u_z = U_z\cos\theta` single-valued needs :math:`U_z = 0`;
:math:`u_x = U_r\cos^2\theta - U_\theta\sin^2\theta` and :math:`u_y =
(U_r + U_\theta)\sin\theta\cos\theta` independent of :math:`\theta` need
:math:`U_r + U_\theta = 0`, i.e. :math:`b = 0` (then :math:`u_x = U_r`,
:math:`u_y = 0` on the axis).  The same conditions make
:math:`\varepsilon_{\theta\theta}`, :math:`\gamma_{r\theta}` and
:math:`\gamma_{\theta z}` bounded.  Mode-1 rigid motions: a translation
:math:`a = \delta`; a rotation :math:`\omega` about the transverse axis y
through the origin, :math:`a = \omega z, b = 0, U_z = -\omega r` (both strain-free).

**Mid-plane conditions** (z = 0; the lower sphere is not meshed).  The
body is invariant under the mirror :math:`z \to -z` and under the 180°
rotation :math:`C_2` about any transverse axis in the mid-plane.

* torsion (sections rotated by :math:`\pm\varphi/2` about z): the load is
  mirror-antisymmetric (the mirror of a rotation about z is the same rotation
  of the mirrored section), so :math:`U_\theta` is odd in z: :math:`U_\theta = 0`;
* bending (sections rotated by :math:`\pm\theta/2` about y): the mirror maps
  the upper section's rotation to the opposite rotation of the lower one, so
  the field is mirror-symmetric: :math:`U_z` odd, :math:`U_z = 0`;
  :math:`U_r, U_\theta` free;
* shear (sections translated by :math:`\pm\delta/2` along x): the load is
  invariant under :math:`C_2` about y, :math:`(x,y,z) \to (-x,y,-z)`.  A
  mode-1 field is also odd under the mirror :math:`x \to -x`
  (:math:`u(-x,y,z) = (u_x, -u_y, -u_z)(x,y,z)`), and :math:`C_2` is that
  mirror times the mid-plane mirror, so the :math:`C_2` symmetry of a
  mode-1 field is its *antisymmetry* under :math:`z \to -z`:
  :math:`U_r, U_\theta` odd, :math:`U_z` even, i.e. :math:`a = b = 0` and
  :math:`U_z` free on the mid-plane.  The condition is local, so the half
  model suffices; tests/test_fourier.py checks it against the mirrored full body.

**Section motions** (the loaded section z = z_c passes through the sphere's
centre): a translation :math:`t` of the centre along x and a rotation
:math:`\omega` about y through the centre move it by :math:`a = t, b = 0,
U_z = -\omega r`.  Torsion prescribes :math:`U_\theta = \varphi r/2`.
Bending prescribes :math:`U_z`; its in-plane components :math:`a, b` are
free (default: a frictionless platen; the section's common translation is then
a rigid-body mode, pinned by :math:`a = 0` at the axis on the mid-plane, where
the reaction is zero) or clamped to the rigid motion (:math:`a = b = 0`).
Shear prescribes the in-plane translation and holds the rotation
(:math:`U_z = 0`), so every component of its section is prescribed and the
two section conditions coincide.

Generalised forces are the work-conjugates of the section motions: the sum
of the prescribed dofs' reactions weighted by the motion's nodal values, so
the half model's 2 x 2 matrices are symmetric by construction; the mid-plane's
reactions give the same force (moment) independently (equilibrium).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ..case import BondedPair, check
from .axisymmetric import MAX_DOFS as AXISYMMETRIC_MAX_DOFS  # the normal load's budget: the same meshes
from .axisymmetric import element_stiffness, intorder
from .lateral import class_matrix, lateral_matrix, lateral_summary, rigid_body_residual  # re-exported
from .linalg import Constrained, Pattern
from .mesh2d import MAX_MESH_SCALE, AxisymmetricMesh, MeshSizes, mesh_half_model
from .mesher import check_jacobians
from .refinement import Budget, conclude, refine
from .result import ELEMENT_ORDERS, LOADED_SECTIONS, FEResult, Level, check_choice

__all__ = ["FOURIER_LOADS", "CLASSES", "torsion_elasticity", "mode1_elasticity", "element", "strain_operators",
           "elasticity_matrix", "lame_matrices", "assemble",
           "Constraints", "constraints", "solve_columns", "solve_class", "class_matrix", "lateral_matrix",
           "rigid_body_residual", "lateral_summary", "half_lateral", "solve_mesh", "solve_level", "solve",
           "centre_height"]

#: The loads of this module (the normal load is :mod:`bondcontact.fem.axisymmetric`'s).
FOURIER_LOADS = ("torsion", "bending", "shear")
#: The three problems on the half model: torsion (mode 0), and the mirror-symmetric ("bending") and
#: C2-symmetric ("shear") classes of mode 1.
CLASSES = ("torsion", "bending", "shear")


def torsion_elasticity(E: float, nu: float):
    r"""Mode 0 with :math:`U_\theta` alone, weighted by :math:`2\pi r`: :math:`\mu(\gamma_{r\theta}^2 + \gamma_{\theta z}^2)`."""
    from skfem import BilinearForm
    from skfem.models.elasticity import lame_parameters

    _, mu = lame_parameters(E, nu)

    @BilinearForm
    def form(u, v, p):
        r = p.x[0]
        return 2.0 * np.pi * r * mu * ((u.grad[0] - u / r) * (v.grad[0] - v / r) + u.grad[1] * v.grad[1])

    return form


def _mode1_strain(w, r):
    """Mode-1 strains from the fields (a, b, U_z): the cos-terms (rr, zz, tt) and the shears (rz, rt, tz)."""
    ga, gb, gz = w.grad[0], w.grad[1], w.grad[2]
    hoop = 2.0 * w[1] / r  # (U_r + U_theta) / r
    dur_dr, dur_dz = ga[0] + gb[0], ga[1] + gb[1]
    dut_dr, dut_dz = gb[0] - ga[0], gb[1] - ga[1]
    return (dur_dr, gz[1], hoop), (dur_dz + gz[0], dut_dr - hoop, dut_dz - w[2] / r)


def mode1_elasticity(E: float, nu: float):
    r"""Mode 1 on the fields :math:`(a, b, U_z)`, weighted by :math:`\pi r` (the :math:`\theta`-integral of cos² and sin²)."""
    from skfem import BilinearForm
    from skfem.models.elasticity import lame_parameters

    lam, mu = lame_parameters(E, nu)

    @BilinearForm
    def form(u, v, p):
        r = p.x[0]
        (e1, e2, e3), (g1, g2, g3) = _mode1_strain(u, r)
        (f1, f2, f3), (h1, h2, h3) = _mode1_strain(v, r)
        work = lam * (e1 + e2 + e3) * (f1 + f2 + f3) + 2.0 * mu * (e1 * f1 + e2 * f2 + e3 * f3) \
            + mu * (g1 * h1 + g2 * h2 + g3 * h3)
        return np.pi * r * work

    return form


def element(problem: str, element_order: int = 2):
    """The element of ``problem``: scalar (torsion) or three-component (mode 1) Lagrange of degree ``element_order``."""
    from skfem import ElementTriP1, ElementTriP2, ElementVector

    scalar = ElementTriP2() if element_order == 2 else ElementTriP1()
    return scalar if problem == "torsion" else ElementVector(scalar, 3)


def strain_operators(problem: str, basis) -> tuple[np.ndarray, np.ndarray]:
    """``(B, W)``: each local basis function's strains (nel, nqp, ncomp, nloc) and the weights (nel, nqp).

    Torsion: (gamma_rt, gamma_tz), W = 2 pi r dx; mode 1: (rr, zz, tt, rz, rt, tz) of :func:`_mode1_strain`,
    W = pi r dx: the integrands of :func:`torsion_elasticity` and :func:`mode1_elasticity`.
    """
    r = np.asarray(basis.global_coordinates()[0])
    ncomp = 2 if problem == "torsion" else 6
    B = np.empty((*r.shape, ncomp, basis.Nbfun))
    for i, (phi,) in enumerate(basis.basis):
        if problem == "torsion":
            strains = (phi.grad[0] - phi / r, phi.grad[1])
        else:
            normal, shear = _mode1_strain(phi, r)
            strains = (*normal, *shear)
        for c, e in enumerate(strains):
            B[..., c, i] = e
    return B, (2.0 if problem == "torsion" else 1.0) * np.pi * r * basis.dx


def elasticity_matrix(problem: str, E: float, nu: float) -> np.ndarray:
    """Stress from the strains of :func:`strain_operators` (engineering shears): mu I (torsion), 6 x 6 (mode 1)."""
    from skfem.models.elasticity import lame_parameters

    lam, mu = lame_parameters(E, nu)
    if problem == "torsion":
        return mu * np.eye(2)
    D = np.zeros((6, 6))
    D[:3, :3] = lam
    D[np.arange(6), np.arange(6)] += np.array([2.0 * mu] * 3 + [mu] * 3)
    return D


def lame_matrices(problem: str) -> tuple[np.ndarray, np.ndarray]:
    """``(D_lambda, D_mu)`` with :func:`elasticity_matrix` ``= lambda D_lambda + mu D_mu`` (torsion has no lambda
    part: ``D_lambda = 0``)."""
    if problem == "torsion":
        return np.zeros((2, 2)), np.eye(2)
    return np.pad(np.ones((3, 3)), ((0, 3), (0, 3))), np.diag([2.0, 2.0, 2.0, 1.0, 1.0, 1.0])


def assemble(mesh, materials: dict[str, tuple[float, float]], problem: str, element_order: int = 2):
    """Stiffness matrix (CSR) and basis of ``problem`` on a mesh whose subdomains are the keys of ``materials``.

    The element matrices are the quadrature of W B^T D B (:func:`strain_operators`, the same integrals as the
    forms above; tests/test_fourier.py checks both give one matrix), summed into one
    :class:`~bondcontact.fem.linalg.Pattern` as the normal load's are (:mod:`bondcontact.fem.axisymmetric`).
    """
    from skfem import Basis

    check_choice("problem", problem, CLASSES)
    kind = "torsion" if problem == "torsion" else "mode1"
    elem, q = element(problem, element_order), intorder(element_order)
    for name in materials:
        check_jacobians(mesh, q, mesh.subdomains[name], f"{name} subdomain")
    basis = Basis(mesh, elem, intorder=q)
    pattern = Pattern(basis.element_dofs, basis.N)
    B, W = strain_operators(kind, basis)
    data = np.zeros(pattern.nnz)
    for name, (E, nu) in materials.items():
        elements = mesh.subdomains[name]
        data += pattern.assemble(element_stiffness(B[elements], W[elements], elasticity_matrix(kind, E, nu)),
                                 elements)
    return pattern.matrix(data), basis


@dataclass
class Constraints:
    """Prescribed dofs of one problem and the nodal values of its unit section motions.

    ``motions`` maps a motion's name to a full-length vector (nonzero only on
    prescribed dofs of the loaded section); ``midplane`` the same motion
    applied to the mid-plane (its reactions give the equal and opposite force
    independently).
    """

    D: np.ndarray
    motions: dict[str, np.ndarray]
    midplane: dict[str, np.ndarray]


def _dofs(basis, boundary: str, component: str | None):
    dofs = basis.get_dofs(boundary)
    return dofs.all() if component is None else dofs.all(component)


def constraints(basis, problem: str, loaded_section: str = "free") -> Constraints:
    """The axis, mid-plane and section conditions of ``problem`` (module docstring), from the named boundaries.

    Motions of the upper section: ``phi`` (torsion, rotation about z),
    ``t`` (translation of the centre along x) and ``w`` (rotation about y
    through the centre).  The shear class has both ``t`` and ``w`` (the
    common rotation of the pair, for the lateral matrix); the bending class
    has ``w`` and, clamped, ``t`` (the common translation, a rigid-body mode).
    """
    check_choice("problem", problem, CLASSES)
    check_choice("loaded_section", loaded_section, LOADED_SECTIONS)
    r = basis.doflocs[0]
    N = basis.N

    def vector(dofs, values):
        x = np.zeros(N)
        x[dofs] = values
        return x

    if problem == "torsion":
        loaded, mid, axis = (_dofs(basis, g, None) for g in ("loaded", "midplane", "axis"))
        D = np.unique(np.concatenate([loaded, mid, axis]))
        return Constraints(D, {"phi": vector(loaded, r[loaded])}, {"phi": vector(mid, r[mid])})

    a_load, b_load, w_load = (_dofs(basis, "loaded", c) for c in ("u^1", "u^2", "u^3"))
    a_mid, b_mid, w_mid = (_dofs(basis, "midplane", c) for c in ("u^1", "u^2", "u^3"))
    fixed = [w_load, _dofs(basis, "axis", "u^2"), _dofs(basis, "axis", "u^3")]  # U_z on the section; b, U_z on the axis
    translate, rotate = vector(a_load, 1.0), vector(w_load, -r[w_load])
    if problem == "shear":
        fixed += [a_load, b_load, a_mid, b_mid]
        motions = {"t": translate, "w": rotate}
        midplane = {"t": vector(a_mid, 1.0)}
    else:  # bending: mirror symmetry, U_z = 0 on the mid-plane
        fixed.append(w_mid)
        midplane = {"w": vector(w_mid, -r[w_mid])}
        if loaded_section == "clamped":
            fixed += [a_load, b_load]
            motions = {"t": translate, "w": rotate}
        else:  # in-plane free: pin the common translation where the axis meets the mid-plane
            pin = np.intersect1d(_dofs(basis, "axis", "u^1"), a_mid)  # the one node on both
            if pin.size != 1:
                raise ValueError(f"expected one node where the axis meets the mid-plane, found {pin.size}")
            fixed.append(pin)
            motions = {"w": rotate}
    return Constraints(np.unique(np.concatenate(fixed)), motions, midplane)


def solve_columns(K, D: np.ndarray, motions: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Solve K x = 0 on the free dofs for each prescribed motion (one L D L^T factorisation); return the solutions.

    :class:`~bondcontact.fem.linalg.Constrained`, the normal load's solver (the free block is positive definite:
    every problem's conditions remove the rigid-body modes); it checks each residual.
    """
    pattern = Pattern.from_matrix(K)
    solved = Constrained(pattern, D).solve_many(K.data, list(motions.values()))
    return {name: x for name, (x, _) in zip(motions, solved)}


def solve_class(K, basis, problem: str, loaded_section: str = "free") -> dict:
    """Solve one problem; return its section forces ``G[i][j]`` (force i for unit motion j) and the mid-plane's.

    ``forces[(i, j)]``: generalised force conjugate to motion ``i`` on the
    upper section for the unit motion ``j`` (N for ``t``, N m for ``w`` and
    ``phi``); ``midplane[(i, j)]``: the mid-plane's reaction conjugate to ``i``.
    """
    c = constraints(basis, problem, loaded_section)
    solutions = solve_columns(K, c.D, c.motions)
    forces, midplane = {}, {}
    for j, x in solutions.items():
        reaction = K @ x
        for i, m in c.motions.items():
            forces[(i, j)] = float(m @ reaction)
        for i, m in c.midplane.items():
            midplane[(i, j)] = float(m @ reaction)
    return {"forces": forces, "midplane": midplane, "solutions": solutions, "constraints": c}


#: The load's stiffness from its class's upper-section forces, per unit *relative* motion (the section
#: moves by half of it): k = G / 2 for the unit half-model motion.
_VALUE = {"torsion": ("phi", "phi"), "bending": ("w", "w"), "shear": ("t", "t")}


def solve_mesh(mesh, materials: dict[str, tuple[float, float]], load: str, element_order: int = 2,
               loaded_section: str = "free", also: tuple[str, ...] = ()) -> dict:
    """Assemble and solve ``load`` (and the classes in ``also``, on the same matrix) on one mesh.

    Returns ``{"stiffness", "midplane_stiffness", "ndofs", "classes": {problem: solve_class(...)},
    "t_assemble", "t_solve"}``; stiffnesses are per unit relative motion of the two sections.
    """
    check_choice("load", load, FOURIER_LOADS)
    t0 = time.perf_counter()
    K, basis = assemble(mesh, materials, "torsion" if load == "torsion" else "bending", element_order)
    t1 = time.perf_counter()
    classes = {p: solve_class(K, basis, p, loaded_section) for p in dict.fromkeys((load, *also))}
    t2 = time.perf_counter()
    stiffness, midplane = own_force(load, classes[load])
    return {"stiffness": stiffness, "midplane_stiffness": midplane,
            "ndofs": int(basis.N), "classes": classes, "basis": basis, "K": K,
            "t_assemble": t1 - t0, "t_solve": t2 - t1}


def own_force(load: str, solved: dict) -> tuple[float, float]:
    """``(stiffness, from the mid-plane)`` of ``load`` from its class's forces for unit section motions.

    The section moves by half the relative motion, so k = G/2; at equilibrium
    the mid-plane's conjugate reaction is -G.
    """
    i, j = _VALUE[load]
    return 0.5 * solved["forces"][(i, j)], -0.5 * solved["midplane"][(i, j)]


def level_info(classes: dict) -> dict:
    """JSON-serialisable section forces of every solved class: ``{problem: {"i,j": value}}``."""
    return {p: {f"{i},{j}": v for (i, j), v in c["forces"].items()} for p, c in classes.items()}


def solve_level(case: BondedPair, load: str, mesh_scale: float = 1.0, element_order: int = 2,
                loaded_section: str = "free", sizes: MeshSizes = MeshSizes(), also: tuple[str, ...] = (),
                return_fields: bool = False):
    """Mesh (the normal load's half-model mesh), assemble and solve one level of ``load``.

    ``Level.value`` is the load's stiffness (N m/rad for torsion and bending,
    N/m for shear), ``check_value`` the same from the mid-plane's reactions;
    ``info["section_forces"]`` the section forces of every class solved
    (``load`` and ``also``), from which :func:`bondcontact.fem.lateral.lateral_matrix` is built.
    """
    check_choice("load", load, FOURIER_LOADS)
    check_choice("loaded_section", loaded_section, LOADED_SECTIONS)
    # a section whose in-plane motion is prescribed (shear; bending clamped) meets the free sphere surface
    # at the equator in a singular edge, as the clamped normal load does: grade toward it the same way
    grade = load == "shear" or (load == "bending" and loaded_section == "clamped")
    am: AxisymmetricMesh = mesh_half_model(case, mesh_scale, element_order, sizes, grade_loaded_edge=grade)
    materials = {"sphere": (case.Ep, case.poisson), "bond": (case.Eb, case.poisson_bond)}
    out = solve_mesh(am.mesh, materials, load, element_order, loaded_section, also)
    level = Level(mesh_scale=mesh_scale, element_order=element_order, ndofs=out["ndofs"], value=out["stiffness"],
                  check_value=out["midplane_stiffness"], min_scaled_jacobian=am.min_scaled_jacobian,
                  t_mesh_s=am.meshing_time_s, t_assemble_s=out["t_assemble"], t_solve_s=out["t_solve"],
                  info={"section_forces": level_info(out["classes"])})
    if return_fields:
        return level, out
    return level


def centre_height(case: BondedPair) -> float:
    """Height of the sphere centre (and loaded section) above the mid-plane, z_c = Rp + Lc/2 (m)."""
    return case.Rp + 0.5 * case.Lc


def half_lateral(case: BondedPair, load: str, loaded_section: str, out: dict) -> tuple[dict, str]:
    """The half model's :func:`lateral_summary` from the finest level's fields ``out`` of ``load``'s ladder
    (the other mode-1 class solved once on its matrix), and which entries that solve gave."""
    other = "shear" if load == "bending" else "bending"
    forces = {p: c["forces"] for p, c in out["classes"].items()}
    forces[other] = solve_class(out["K"], out["basis"], other, loaded_section)["forces"]
    return lateral_summary(centre_height(case), forces["shear"], forces["bending"]), f"the {other} entries"


def solve(
    case: BondedPair,
    load: str,
    rtol: float = 1e-3,
    loaded_section: str = "free",
    element_order: int = 2,
    mesh_scale: float | None = None,
    ratio: float = 0.5,
    max_levels: int = 7,
    sizes: MeshSizes = MeshSizes(),
    max_dofs: int = AXISYMMETRIC_MAX_DOFS,
    allow_unconverged: bool = False,
    lateral: bool = True,
    level=None,
    model: str = "axisymmetric",
    lateral_of=None,
) -> FEResult:
    """Refine ``load``'s stiffness until its estimated relative error is below ``rtol`` (the one refinement loop).

    Levels, acceptance and budget as :func:`bondcontact.fem.axisymmetric.solve`.
    For bending and shear (with ``lateral``), the other mode-1 class is solved
    once more on the finest mesh (same matrix) to complete
    ``lateral_stiffness_matrix`` (:func:`lateral_summary`); its entries of the
    other class carry no estimate of their own (that class's own ladder gives one).
    ``level`` (default :func:`solve_level`), ``model`` and ``lateral_of`` (default :func:`half_lateral`)
    let the full pair (:func:`bondcontact.fem.fourier_pair.solve`) use the same ladder.
    """
    rtol = check("rtol", rtol)
    check_choice("load", load, FOURIER_LOADS)
    check_choice("loaded_section", loaded_section, LOADED_SECTIONS)
    check_choice("element_order", element_order, ELEMENT_ORDERS)
    started = time.perf_counter(), time.process_time()
    start = MAX_MESH_SCALE if mesh_scale is None else float(mesh_scale)
    last: dict = {}
    level_of = solve_level if level is None else level

    def level_at(s: float) -> Level:
        lv, last["out"] = level_of(case, load, s, element_order, loaded_section, sizes, return_fields=True)
        return lv

    ref = refine(level_at, start, ratio, rtol, Budget(max_levels, max_dofs))
    result = conclude(ref, model=model, case=case, label=f"{case.label()}, load={load}",
                      loaded_section=loaded_section, started=started, allow_unconverged=allow_unconverged,
                      load=load)
    if lateral and load in ("bending", "shear"):
        t0 = time.perf_counter()
        summary, others = (half_lateral if lateral_of is None else lateral_of)(case, load, loaded_section,
                                                                               last["out"])
        result.lateral_stiffness_matrix = {
            **summary,
            "refined": f"{load} (its estimated_rel_error); {others}: one solve on the same finest mesh",
        }
        result.timings["solve_s"] += time.perf_counter() - t0
        result.wall_time_s = time.perf_counter() - started[0]
        result.timings["cpu_s"] = time.process_time() - started[1]
    return result
