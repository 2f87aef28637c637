r"""Torsion, bending and shear of the FULL pair: Fourier modes 0 and 1 on both spheres and the whole bond.

The forms, elements, assembly and axis conditions are those of the half model
(:mod:`bondcontact.fem.fourier`: mode 0 with :math:`U_\theta` alone for
torsion, mode 1 on the fields :math:`(a, b, U_z)` for bending and shear); the
mesh is the full pair's (:mod:`bondcontact.fem.mesh2d_pair`, one material per
subdomain, :func:`bondcontact.fem.axisymmetric_pair.materials`).  There is no
mid-plane and no mid-plane condition: both loaded sections (``loaded_i`` at
the centre of sphere i, :math:`z_i = -(R_i + L_c/2)`; ``loaded_j`` at
:math:`z_j = R_j + L_c/2`) are moved, each by its own rigid motion.

**Section motions** (as in the half model, one per section k = i, j, about
its own centre): translation :math:`t_k` along x (:math:`a = t_k`) and
rotation :math:`\omega_k` about y through the centre (:math:`U_z = -\omega_k r`,
:math:`a = 0`: the section passes through the centre), :math:`b = 0`;
torsion :math:`U_\theta = \varphi_k r`.  Generalised forces are the
work-conjugate reactions (Q_k in N, M_k in N m about the centre of k, on the
body), so every matrix below is symmetric by construction.

**The lateral matrix** :math:`K` maps :math:`(t_i, \omega_i, t_j, \omega_j)` to
:math:`(Q_i, M_i, Q_j, M_j)`.  With every component of both sections
prescribed (rigid sections: ``loaded_section="clamped"``) it is four solves
of one factorisation.  Its null vectors are the pair's rigid motions: the
translation :math:`(1, 0, 1, 0)` and the rotation about the origin,
:math:`(z_i, 1, z_j, 1)`, which couples translation and rotation through the
centre distance :math:`d = z_j - z_i = R_i + R_j + L_c`; equivalently (K
symmetric) the section forces balance: :math:`Q_i + Q_j = 0`,
:math:`M_i + M_j = -d\,Q_j`.

**The stiffnesses** (per unit relative motion, each section moving by half of
it; unchanged when i and j are swapped, which turns the pair over by a
180-degree rotation about y, t -> -t, omega -> omega):

* ``kt``: :math:`M_j` for :math:`\varphi_j - \varphi_i = 1` (a common rotation is rigid; :math:`M_i = -M_j`);
* ``ks``: :math:`Q_j` for :math:`t_j - t_i = 1` with both rotations held (a common translation is rigid),
  :math:`= u^T K u`, :math:`u = (-\tfrac12, 0, \tfrac12, 0)`;
* ``coupling_i``, ``coupling_j``: the moments :math:`M_i, M_j` of that solve, about each sphere's own centre;
  they sum to :math:`-d\,k_s` and are equal, :math:`-z_c k_s`, only for an equal pair; ``coupling`` is
  ``coupling_i``, the moment about the particle's centre (all normalisations are particle i's); a swap
  exchanges the two;
* ``kb``, ``loaded_section="free"`` (frictionless platens: :math:`U_z` prescribed, the in-plane
  components free; the common translation is pinned at one axis node, where the reaction is zero): a pure
  couple, :math:`Q_i = Q_j = 0`, :math:`M_j = -M_i` for :math:`\omega_j - \omega_i = 1`, however the
  rotation is split;
* ``kb``, ``"clamped"`` (rigid sections, translations held): the sections now carry a shear force unless
  the pair is equal, so :math:`M_j \ne -M_i` and the split matters; kb is the work-conjugate
  :math:`v^T K v`, :math:`v = (0, -\tfrac12, 0, \tfrac12)`, i.e. :math:`(M_j - M_i)/2`, the moment of
  an equal pair.

With free sections, the reported matrix is built as the half model's is (its shear entries from rigid
sections, its bending entries from free ones): the symmetric matrix with the rigid motions as null vectors,
:math:`K u` the rigid-section shear solve's forces and the pure-couple stiffness (the energy of a relative
rotation minimised over the relative translation) the free bending kb.  For an equal pair it is the half
model's matrix (tests/test_fourier_pair.py).

Each level's ``check_value`` is the same stiffness from the other section's reactions (equal at
equilibrium): :math:`-M_i` (torsion, free bending), :math:`-Q_i` (shear), :math:`M_j + d Q_j/2`
(clamped bending).  :func:`solve` refines with the one loop of :mod:`bondcontact.fem.refinement`.
"""

from __future__ import annotations

import time

import numpy as np

from ..case import BondedPair
from .axisymmetric import MAX_DOFS as AXISYMMETRIC_MAX_DOFS
from .axisymmetric import geometry
from .axisymmetric_pair import materials
from .condensed import condense_sweep
from .fourier import FOURIER_LOADS, Constraints, assemble, lame_matrices, solve_columns
from .lateral import record, rigid_body_residual
from .mesh2d import MeshSizes
from .mesh2d_pair import mesh_pair_model
from .mesh_reuse import sweep_mesh
from .reduced import for_sweep, reduced_info, sweep_order
from .result import LOADED_SECTIONS, FEResult, Level, check_choice

__all__ = ["PROBLEMS", "MOTIONS", "centres", "problem_of", "constraints", "section_forces", "relative_motion",
           "stiffness_of", "rigid_motions", "sweep_motions", "sweep_values", "lateral_summary", "pair_lateral",
           "solve_mesh", "solve_level", "solve", "solve_cases", "coupling_of"]

#: The problems on the full pair: torsion (mode 0), rigid sections (mode 1, the lateral matrix) and
#: frictionless sections in bending (mode 1, U_z prescribed).
PROBLEMS = ("torsion", "lateral", "bending_free")
#: The unit section motions of each problem, in matrix order.
MOTIONS = {"torsion": ("phi_i", "phi_j"), "lateral": ("t_i", "w_i", "t_j", "w_j"), "bending_free": ("w_i", "w_j")}


def centres(case: BondedPair) -> tuple[float, float]:
    """Heights of the centres of spheres i and j (and their loaded sections) above the gap's middle (m)."""
    return -(case.Ri + 0.5 * case.Lc), case.Rj + 0.5 * case.Lc


def problem_of(load: str, loaded_section: str) -> str:
    """The problem whose solves give ``load``'s stiffness."""
    if load == "torsion":
        return "torsion"
    return "bending_free" if load == "bending" and loaded_section == "free" else "lateral"


def constraints(basis, problem: str) -> Constraints:
    """Axis and section conditions of ``problem`` on the full-pair mesh (named boundaries only).

    ``motions`` in the order of :data:`MOTIONS`; there is no mid-plane (``midplane`` is empty).
    """
    check_choice("problem", problem, PROBLEMS)
    r = basis.doflocs[0]

    def vector(dofs, values):
        x = np.zeros(basis.N)
        x[dofs] = values
        return x

    def dofs(group, component=None):
        d = basis.get_dofs(group)
        return d.all() if component is None else d.all(component)

    if problem == "torsion":
        li, lj = dofs("loaded_i"), dofs("loaded_j")
        D = np.unique(np.concatenate([li, lj, dofs("axis")]))
        return Constraints(D, {"phi_i": vector(li, r[li]), "phi_j": vector(lj, r[lj])}, {})
    fixed = [dofs("axis", "u^2"), dofs("axis", "u^3")]  # b = U_z = 0 on the axis
    motions = {}
    for k in "ij":
        a, b, w = (dofs(f"loaded_{k}", c) for c in ("u^1", "u^2", "u^3"))
        fixed.append(w)
        if problem == "lateral":
            fixed += [a, b]
            motions[f"t_{k}"] = vector(a, 1.0)
        motions[f"w_{k}"] = vector(w, -r[w])
    if problem == "bending_free":  # the common translation is free: pin it where the axis meets loaded_i
        pin = np.intersect1d(dofs("axis", "u^1"), dofs("loaded_i", "u^1"))
        if pin.size != 1:
            raise ValueError(f"expected one node where the axis meets loaded_i, found {pin.size}")
        fixed.append(pin)
    return Constraints(np.unique(np.concatenate(fixed)), {m: motions[m] for m in MOTIONS[problem]}, {})


def section_forces(K, basis, problem: str) -> np.ndarray:
    """``G[m, n]``: the generalised force conjugate to motion m for the unit motion n (one factorisation)."""
    c = constraints(basis, problem)
    solutions = solve_columns(K, c.D, c.motions)
    names = MOTIONS[problem]
    return np.array([[c.motions[m] @ (K @ solutions[n]) for n in names] for m in names])


def relative_motion(load: str, problem: str) -> np.ndarray:
    """The coefficients, over :data:`MOTIONS` of ``problem``, of ``load``'s unit relative motion (halves each)."""
    if problem != "lateral":
        return np.array([-0.5, 0.5])  # phi_i, phi_j or w_i, w_j
    return np.array([-0.5, 0.0, 0.5, 0.0]) if load == "shear" else np.array([0.0, -0.5, 0.0, 0.5])


def stiffness_of(load: str, problem: str, f: np.ndarray, d: float) -> tuple[float, float]:
    """``(stiffness, from the other section)`` of ``load`` from the section forces ``f`` of its relative motion.

    ``f`` is conjugate to :data:`MOTIONS` of ``problem`` (``G @ relative_motion(load, problem)``); ``d`` the
    centre distance.  Module docstring: which reaction gives which stiffness.
    """
    if problem in ("torsion", "bending_free"):
        return float(f[1]), float(-f[0])
    Q_i, M_i, Q_j, M_j = f
    if load == "shear":
        return float(Q_j), float(-Q_i)
    return float(0.5 * (M_j - M_i)), float(M_j + 0.5 * d * Q_j)  # clamped bending: translations held


def rigid_motions(z: tuple[float, float]) -> dict[str, np.ndarray]:
    """The pair's rigid lateral motions over ``MOTIONS["lateral"]`` (``z`` the centres' heights): the common
    translation and the rotation about the origin, the null vectors of the rigid-section matrix."""
    return {"translation": np.array([1.0, 0.0, 1.0, 0.0]), "rotation": np.array([z[0], 1.0, z[1], 1.0])}


def sweep_motions(load: str, problem: str) -> dict[str, np.ndarray]:
    """The relative motions a sweep solves for ``load`` (coefficients over :data:`MOTIONS` of ``problem``).

    Every force a sweep reads is one of these motions' (the rest of each problem's motions are rigid and carry
    none), so it solves one motion where :func:`section_forces` solves two or four: torsion and bending the
    relative rotation; shear the relative translation and, for the coupling, the relative rotation (with both,
    every force of the relative translation is a Galerkin form: :func:`sweep_values`)."""
    out = {"relative": relative_motion(load, problem)}
    if problem == "lateral" and load == "shear":
        out["rotation"] = relative_motion("bending", problem)
    return out


def sweep_values(load: str, problem: str, F: np.ndarray, z: tuple[float, float],
                 galerkin: bool) -> tuple[float, float, float]:
    r"""``(stiffness, check, coupling_i)`` of ``load`` from the reactions ``F`` of :func:`sweep_motions`.

    ``F[m, s]`` is the force conjugate to motion m of :data:`MOTIONS` for the solved motion s; ``coupling_i``
    is NaN but for shear.  On an exactly solved level these are :func:`stiffness_of`'s reactions.  On a level
    solved in a reduced basis (``galerkin``: :mod:`bondcontact.fem.reduced`) one section's reaction is linear
    in the solution's error, but the work-conjugate forms :math:`W^T F` of the solved motions are Galerkin
    forms, quadratic in it (the free part of every solved motion is in the basis): the stiffness is the
    energy :math:`w^T F w`, the check stays the other section's reaction, and the coupling :math:`M_i` is read
    from the 2 x 2 forms of the relative translation and rotation with the rigid motions as null vectors (as
    :func:`lateral_summary` builds its matrix)."""
    motions = sweep_motions(load, problem)
    f = F[:, 0]
    value, check = stiffness_of(load, problem, f, z[1] - z[0])
    coupling = float("nan")
    if not galerkin:
        return value, check, float(f[1]) if len(motions) == 2 else coupling
    W = np.column_stack(list(motions.values()))
    forms = W.T @ F
    value = float(forms[0, 0])
    if len(motions) == 2:
        Ti = np.linalg.inv(np.column_stack([*motions.values(), *rigid_motions(z).values()]))
        coupling = float((Ti[:2].T @ (0.5 * (forms + forms.T))[:, 0])[1])
    return value, check, coupling


def lateral_summary(lateral: np.ndarray, z: tuple[float, float], bending_free: np.ndarray | None = None) -> dict:
    r"""The pair's 4 x 4 lateral matrix with its units, ks, kb, the couplings and the rigid-body check.

    ``lateral``: the rigid-section forces (:func:`section_forces`, problem ``lateral``); ``z`` the centres'
    heights; ``bending_free``: the free-section bending forces, given for ``loaded_section="free"`` (the
    matrix is then the hybrid of the module docstring).
    """
    z_i, z_j = z
    d = z_j - z_i
    G = np.asarray(lateral, dtype=float)
    u, v = np.array([-0.5, 0.0, 0.5, 0.0]), np.array([0.0, -0.5, 0.0, 0.5])
    modes = rigid_motions(z)
    f_s = G @ u
    ks = float(f_s[2])
    if bending_free is None:
        K, kb = G, float(v @ G @ v)
    else:
        kb = float(0.5 * (bending_free[1, 1] - bending_free[1, 0]))
        k_sv = float(v @ f_s)
        k = np.array([[u @ f_s, k_sv], [k_sv, kb + k_sv**2 / (u @ f_s)]])
        Ti = np.linalg.inv(np.column_stack([u, v, *modes.values()]))
        K = Ti[:2].T @ k @ Ti[:2]
    # measured on the rigid-section solves (the free matrix has the null vectors by construction)
    residual = rigid_body_residual(G, modes)
    return record(K, modes, residual, float(np.abs(G - G.T).max() / np.abs(G).max()),
                  displacements=["t_i (m)", "theta_i (rad)", "t_j (m)", "theta_j (rad)"],
                  forces=["Q_i (N)", "M_i (N m)", "Q_j (N)", "M_j (N m)"],
                  convention="translations of the sphere centres along x, rotations about y, moments about each "
                             "sphere's own centre; a section rotated by theta about y moves by u_z = -theta x; "
                             "sphere i below the gap (centre at z_i < 0), j above",
                  ks=ks, kb=kb, coupling=float(f_s[1]),
                  reading="ks: Q_j per relative translation t_j - t_i, rotations held; kb: moment per relative "
                          "rotation theta_j - theta_i, free sections a pure couple (M_j = -M_i), clamped sections "
                          "with translations held the work-conjugate (M_j - M_i)/2; coupling_i, coupling_j: M_i, "
                          "M_j of the ks solve (sum -d ks, d the centre distance); coupling = coupling_i",
                  coupling_i=float(f_s[1]), coupling_j=float(f_s[3]), centre_distance_m=d)


def solve_mesh(mesh, mats: dict[str, tuple[float, float]], load: str, z: tuple[float, float],
               element_order: int = 2, loaded_section: str = "free", also: tuple[str, ...] = ()) -> dict:
    """Assemble and solve ``load`` (and the problems in ``also``, on the same matrix) on a full-pair mesh.

    Returns ``{"stiffness", "check_stiffness", "ndofs", "forces": {problem: G}, "K", "basis", "t_assemble",
    "t_solve"}``; stiffnesses per unit relative motion of the two sections.
    """
    check_choice("load", load, FOURIER_LOADS)
    check_choice("loaded_section", loaded_section, LOADED_SECTIONS)
    t0 = time.perf_counter()
    K, basis = assemble(mesh, mats, "torsion" if load == "torsion" else "bending", element_order)
    t1 = time.perf_counter()
    problem = problem_of(load, loaded_section)
    forces = {p: section_forces(K, basis, p) for p in dict.fromkeys((problem, *also))}
    stiffness, other = stiffness_of(load, problem, forces[problem] @ relative_motion(load, problem), z[1] - z[0])
    return {"stiffness": stiffness, "check_stiffness": other, "ndofs": int(basis.N), "forces": forces, "K": K,
            "basis": basis, "t_assemble": t1 - t0, "t_solve": time.perf_counter() - t1}


def solve_level(case: BondedPair, load: str, mesh_scale: float = 1.0, element_order: int = 2,
                loaded_section: str = "free", sizes: MeshSizes = MeshSizes(), return_fields: bool = False):
    """Mesh (the normal load's full-pair mesh), assemble and solve one level of ``load``: a Level.

    Graded toward the loaded rims where the load prescribes the sections' in-plane motion (shear, clamped
    bending), as the half model's meshes are (:func:`bondcontact.fem.fourier.solve_level`).
    """
    check_choice("load", load, FOURIER_LOADS)
    check_choice("loaded_section", loaded_section, LOADED_SECTIONS)
    grade = load == "shear" or (load == "bending" and loaded_section == "clamped")
    am = mesh_pair_model(case, mesh_scale, element_order, sizes, grade_loaded_edge=grade)
    out = solve_mesh(am.mesh, materials(case), load, centres(case), element_order, loaded_section)
    level = Level(mesh_scale=mesh_scale, element_order=element_order, ndofs=out["ndofs"], value=out["stiffness"],
                  check_value=out["check_stiffness"], min_scaled_jacobian=am.min_scaled_jacobian,
                  t_mesh_s=am.meshing_time_s, t_assemble_s=out["t_assemble"], t_solve_s=out["t_solve"],
                  info={"section_forces": {p: G.tolist() for p, G in out["forces"].items()}, **am.counts})
    if load == "shear":
        level.info["coupling_i"] = float((np.array(out["forces"]["lateral"]) @ relative_motion(load, "lateral"))[1])
    return (level, out) if return_fields else level


def pair_lateral(case: BondedPair, load: str, loaded_section: str, out: dict) -> tuple[dict, str]:
    """The full pair's :func:`lateral_summary` from the finest level's fields ``out`` of ``load``'s ladder (the
    problems that ladder did not solve, solved once on its matrix), and which entries those solves gave."""
    needed = ("lateral", "bending_free") if loaded_section == "free" else ("lateral",)
    forces = dict(out["forces"])
    for p in needed:
        if p not in forces:
            forces[p] = section_forces(out["K"], out["basis"], p)
    return lateral_summary(forces["lateral"], centres(case), forces.get("bending_free")), "the other entries"


def solve(case: BondedPair, load: str, rtol: float = 1e-3, max_dofs: int = 2 * AXISYMMETRIC_MAX_DOFS,
          **options) -> FEResult:
    """Refine ``load``'s stiffness on the full pair until its estimated relative error is below ``rtol``.

    The half model's ladder, acceptance rule and options (:func:`bondcontact.fem.fourier.solve`), on a mesh of
    both halves (twice the dofs budget), with this module's :func:`solve_level`.  For bending and shear (with
    ``lateral``) the problems the load's ladder did not solve are solved once on the finest mesh (same matrix)
    to complete ``lateral_stiffness_matrix`` (:func:`pair_lateral`); those entries carry no estimate of their own.
    """
    from .fourier import solve as solve_ladder

    return solve_ladder(case, load, rtol, max_dofs=max_dofs, level=solve_level, model="axisymmetric_pair",
                        lateral_of=pair_lateral, **options)


class _SharedLevel:
    """One full-pair mesh level of ``load`` for a geometry: the mesh, its stiffness per material and Lame part
    (:func:`bondcontact.fem.fourier_moduli.assemble_parts`), the load's problem's constraints, the lifts of
    its :func:`sweep_motions` and one Cholesky solver (symbolic part made once, the numbers refactorised per
    case)."""

    def __init__(self, case: BondedPair, load: str, mesh_scale: float, element_order: int, loaded_section: str,
                 sizes: MeshSizes):
        from .fourier_moduli import assemble_parts
        from .linalg import Constrained

        grade = load == "shear" or (load == "bending" and loaded_section == "clamped")  # as solve_level
        # the geometry's meshes are shared with its other loads' sweeps (bondcontact.fem.mesh_reuse)
        self.am = sweep_mesh(mesh_pair_model, geometry(case), case, mesh_scale, element_order, sizes, grade)
        self.problem = problem_of(load, loaded_section)
        self.stiffness = assemble_parts(self.am.mesh, {name: nu for name, (_, nu) in materials(case).items()},
                                        "torsion" if load == "torsion" else "bending", element_order)
        self.constraints = constraints(self.stiffness.basis, self.problem)
        self.solver = Constrained(self.stiffness.pattern, self.constraints.D)
        self.weights = np.column_stack(list(sweep_motions(load, self.problem).values()))  # (motion, solved)
        self.lifts = [sum(c * self.constraints.motions[m] for c, m in zip(w, MOTIONS[self.problem]))
                      for w in self.weights.T]
        # a sweep's condensed solver (bondcontact.fem.condensed) or else its ReducedBasis
        # (bondcontact.fem.reduced), set by solve_cases
        self.condensed = self.reduced = None

    def condense(self):
        """This level's :class:`~bondcontact.fem.condensed.Condensed` solver (functionals: the motions of
        :data:`MOTIONS`), or None where condensation does not apply."""
        from .fourier_moduli import condense_level

        return condense_level(self.stiffness, self.am.mesh, self.constraints.D,
                              {m: self.constraints.motions[m] for m in MOTIONS[self.problem]})

    def forces(self, case: BondedPair) -> np.ndarray:
        """``F[m, s]``: the force conjugate to motion m of :data:`MOTIONS` for the solved motion s of
        :func:`sweep_motions`, at ``case``'s moduli and Poisson ratios."""
        mats = materials(case)
        moduli, poissons = {n: E for n, (E, _) in mats.items()}, {n: nu for n, (_, nu) in mats.items()}
        if self.condensed is not None:
            return self.condensed.forces(moduli, poissons, self.weights)
        if self.reduced is not None:
            solved = self.reduced.solve_many(self.stiffness.coefficients(moduli, poissons), self.lifts)
        else:
            solved = self.solver.solve_many(self.stiffness.data(moduli, poissons), self.lifts)
        return np.array([[self.constraints.motions[m] @ reaction for _, reaction in solved]
                         for m in MOTIONS[self.problem]])


def solve_cases(cases, load: str, rtol: float = 1e-3, loaded_section: str = "free", element_order: int = 2,
                mesh_scale: float | None = None, ratio: float = 0.5, max_levels: int = 7,
                sizes: MeshSizes = MeshSizes(), max_dofs: int = 2 * AXISYMMETRIC_MAX_DOFS,
                allow_unconverged: bool = False, errors: str = "raise", lateral: bool = False) -> list:
    """:func:`solve` ``load`` of each of ``cases`` (one geometry; any moduli and Poisson ratios) on shared levels.

    As :func:`bondcontact.fem.fourier_moduli.solve_cases` for the half model: one ladder for the geometry, each
    level meshed and assembled once (per material and Lame part) and solved for every case not yet accepted;
    each case's levels, values and estimate are those of :func:`solve` alone, to round-off (the sweep's
    Cholesky and assembled parts against the single solve's condensation and element matrices;
    tests/test_speed.py), except on levels large enough for the certified reduced basis of
    :mod:`bondcontact.fem.reduced` (within ``rtol/100``, the bound added to the estimate).  No lateral matrix
    (``lateral=True`` is refused): the coupling of a shear sweep is :func:`coupling_of` its finest level.
    ``errors`` as there.
    """
    from .axisymmetric import sweep_cases
    from .refinement import Budget, conclude_many, refine_many

    check_choice("load", load, FOURIER_LOADS)
    if lateral:
        raise ValueError("the full pair's sweep does not complete the lateral matrix: solve a case for it")
    rtol, cases, started, start = sweep_cases(cases, rtol, loaded_section, element_order, errors, mesh_scale)
    z_i, z_j = centres(cases[0])

    def level_at_many(s: float, active: list) -> dict:
        level = _SharedLevel(cases[active[0]], load, s, element_order, loaded_section, sizes)
        level.condensed = condense_sweep(level.condense, level.stiffness.pattern, [cases[k] for k in active])
        level.reduced = None if level.condensed is not None else for_sweep(
            level.solver, level.stiffness.pattern, level.stiffness.parts,
            lame_matrices("torsion" if load == "torsion" else "mode1"), len(active), rtol)
        active = sweep_order(level.reduced, cases, active)
        t_mesh, t_assemble = level.am.meshing_time_s, level.stiffness.t_assemble_s
        out = {}
        for n, k in enumerate(active):
            t1 = time.perf_counter()
            F = level.forces(cases[k])
            value, check_value, coupling = sweep_values(load, level.problem, F, (z_i, z_j),
                                                        galerkin=level.reduced is not None)
            out[k] = Level(mesh_scale=s, element_order=element_order, ndofs=int(level.stiffness.pattern.n),
                           value=value, check_value=check_value, min_scaled_jacobian=level.am.min_scaled_jacobian,
                           t_mesh_s=0.0 if n else t_mesh, t_assemble_s=0.0 if n else t_assemble,
                           t_solve_s=time.perf_counter() - t1,
                           info={"section_forces": {f"{level.problem} (relative motions)": F.tolist()},
                                 **({"coupling_i": coupling} if load == "shear" else {}), **level.am.counts,
                                 "reused": n > 0, **reduced_info(level.reduced)})
        return out

    refs = refine_many(level_at_many, range(len(cases)), start, ratio, rtol, Budget(max_levels, max_dofs))
    return conclude_many(refs, cases, errors, lambda c: f"{c.label()}, load={load}", model="axisymmetric_pair",
                         loaded_section=loaded_section, started=started, allow_unconverged=allow_unconverged,
                         load=load)


def coupling_of(result) -> float:
    """The coupling (N) of a full-pair shear result, its finest level's ``M_i`` of the relative translation:
    :func:`lateral_summary`'s ``coupling`` (a single solve: the same forces, the same operations), or
    :func:`sweep_values`'s (a sweep)."""
    return float(result.levels[-1]["info"]["coupling_i"])
