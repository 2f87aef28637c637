r"""Several cases on one geometry for the Fourier loads (torsion, bending, shear): each mesh level is assembled
once per material and Lame part, and every choice of moduli and Poisson ratios is a sum of data arrays on one
sparsity pattern (:func:`assemble_parts`); :func:`solve_cases` runs the one refinement loop per case on shared
levels (:func:`bondcontact.fem.refinement.refine_many`).  Split from :mod:`bondcontact.fem.fourier`, whose forms,
constraints and class solves it uses.
"""

from __future__ import annotations

import time

import numpy as np

from ..case import BondedPair
from .axisymmetric import MAX_DOFS as AXISYMMETRIC_MAX_DOFS
from .axisymmetric import geometry, intorder, lame, lame_parts, spread, sweep_cases
from .condensed import condense, condense_sweep
from .fourier import (
    CLASSES,
    FOURIER_LOADS,
    centre_height,
    constraints,
    element,
    lame_matrices,
    lateral_summary,
    level_info,
    own_force,
    strain_operators,
)
from .linalg import Constrained, Pattern
from .mesh2d import MeshSizes, mesh_half_model
from .mesh_reuse import sweep_mesh
from .mesher import check_jacobians
from .reduced import REDUCED_KEYS, for_sweep, reduced_info, sweep_order
from .refinement import Budget
from .result import Level, check_choice

__all__ = ["assemble_parts", "condense_level", "condensed_forces", "solve_moduli", "solve_cases"]


def assemble_parts(mesh, poissons: dict[str, float], problem: str, element_order: int = 2):
    """:class:`~bondcontact.fem.axisymmetric.Stiffness` of ``problem`` on ``mesh``: one data array per subdomain
    and Lame part (``poissons``: subdomain -> the default Poisson ratio), so any moduli and Poisson ratios are a
    sum of data arrays (:meth:`~bondcontact.fem.axisymmetric.Stiffness.data`); the integrals of :func:`assemble`."""
    from skfem import Basis

    from .axisymmetric import Stiffness

    check_choice("problem", problem, CLASSES)
    t0 = time.perf_counter()
    kind = "torsion" if problem == "torsion" else "mode1"
    elem, q = element(problem, element_order), intorder(element_order)
    least = min(check_jacobians(mesh, q, mesh.subdomains[name], f"{name} subdomain") for name in poissons)
    basis = Basis(mesh, elem, intorder=q)
    pattern = Pattern(basis.element_dofs, basis.N)
    B, W = strain_operators(kind, basis)
    parts = lame_parts(pattern, B, W, {name: mesh.subdomains[name] for name in poissons}, lame_matrices(kind))
    return Stiffness(basis, pattern, parts, dict(poissons), least, time.perf_counter() - t0)


class _SharedLevel:
    """One mesh level of ``load`` for a geometry: the mesh, the per-material stiffness, and per class its
    constraints and the L D L^T solver (symbolic part made once, numbers refactorised per modulus)."""

    def __init__(self, case: BondedPair, load: str, mesh_scale: float, element_order: int, loaded_section: str,
                 sizes: MeshSizes):
        grade = load == "shear" or (load == "bending" and loaded_section == "clamped")  # as solve_level
        # the geometry's meshes are shared with its other loads' sweeps (bondcontact.fem.mesh_reuse)
        self.am = sweep_mesh(mesh_half_model, geometry(case), case, mesh_scale, element_order, sizes, grade)
        self.problem = "torsion" if load == "torsion" else "bending"
        self.stiffness = assemble_parts(self.am.mesh, {"sphere": case.poisson, "bond": case.poisson_bond},
                                        self.problem, element_order)
        self.loaded_section = loaded_section
        # (load, cases, rtol) of a sweep whose load's class may solve in a reduced basis (its bound goes into that
        # load's estimates; the other class, which completes a lateral matrix, is factorised case by case)
        self.sweep: tuple[str, int, float] | None = None
        self.swept: list = []  # that sweep's cases on this level (whether condensing its class pays)
        self._classes: dict = {}
        self._factored: dict = {}  # class -> the Lame coefficients of its solver's factorisation

    def _class(self, problem: str):
        if problem not in self._classes:
            c = constraints(self.stiffness.basis, problem, self.loaded_section)
            solver = Constrained(self.stiffness.pattern, c.D)
            swept = self.sweep is not None and self.sweep[0] == problem
            functionals = {**{("motion", i): m for i, m in c.motions.items()},
                           **{("midplane", i): m for i, m in c.midplane.items()}}
            condensed = condense_sweep(lambda: condense_level(self.stiffness, self.am.mesh, c.D, functionals),
                                       self.stiffness.pattern, self.swept) if swept else None
            reduced = None if not swept or condensed is not None else for_sweep(
                solver, self.stiffness.pattern, self.stiffness.parts,
                lame_matrices("torsion" if problem == "torsion" else "mode1"), *self.sweep[1:])
            self._classes[problem] = (c, solver, reduced, condensed)
        return self._classes[problem]

    def reduced(self, problem: str):
        """The reduced basis of ``problem``'s class on this level (None if it is solved case by case)."""
        return self._class(problem)[2]

    def solve(self, case: BondedPair, problems) -> dict:
        """:func:`solve_class`'s ``forces`` and ``midplane`` of each of ``problems`` at ``case``'s moduli.

        A class condensed onto the materials' interface (:mod:`bondcontact.fem.condensed`: a sweep's class of
        at least :data:`~bondcontact.fem.condensed.MIN_CASES` cases) is a dense solve per case.
        A class whose solver was factorised at other moduli is given the spectral spread between the two:
        ``K = sum_m (lambda_m K_m^lambda + mu_m K_m^mu)`` with every part positive semi-definite, so the
        eigenvalues of ``K'^-1 K`` lie between the smallest and the largest ratio of the coefficients
        (:func:`bondcontact.fem.axisymmetric.spread`; at equal Poisson ratios, Ep/Ep' and Eb/Eb'), and on large
        levels :class:`~bondcontact.fem.linalg.Constrained` solves neighbouring moduli by CG on the factors
        it has instead of refactorising."""
        moduli, poissons = {"sphere": case.Ep, "bond": case.Eb}, {"sphere": case.poisson, "bond": case.poisson_bond}
        coefficients = self.stiffness.coefficients(moduli, poissons)
        data = None if self.sweep is not None else self.stiffness.data(moduli, poissons)
        out = {}
        for problem in problems:
            c, solver, reduced, condensed = self._class(problem)
            if condensed is not None:
                out[problem] = condensed_forces(condensed, moduli, poissons, c)
                continue
            if reduced is not None:
                solved = reduced.solve_many(coefficients, list(c.motions.values()))
            else:
                bound = spread(coefficients, self._factored[problem]) if problem in self._factored else None
                data = self.stiffness.data(moduli, poissons) if data is None else data
                solved = solver.solve_many(data, list(c.motions.values()), spread=bound)
                if solver.last == "factorised":
                    self._factored[problem] = coefficients
            forces, midplane = {}, {}
            for j, (_, reaction) in zip(c.motions, solved):
                for i, m in c.motions.items():
                    forces[(i, j)] = float(m @ reaction)
                for i, m in c.midplane.items():
                    midplane[(i, j)] = float(m @ reaction)
            out[problem] = {"forces": forces, "midplane": midplane, **reduced_info(reduced)}
        return out


def condense_level(stiffness, mesh, prescribed, functionals: dict):
    """:func:`bondcontact.fem.condensed.condense` of a level's ``stiffness`` (its materials the subdomains of
    ``mesh``) with the ``prescribed`` dofs and ``functionals`` (name -> weights), or None where it does not apply."""
    subdomains = {name: mesh.subdomains[name] for name in stiffness.poissons}
    return condense(stiffness.pattern, stiffness.parts, stiffness.basis.element_dofs, subdomains, prescribed,
                    functionals, lame)


def condensed_forces(condensed, moduli: dict, poissons: dict, c) -> dict:
    """:func:`solve_class`'s ``forces`` and ``midplane`` of a class's constraints ``c`` by its condensed
    solver (functionals ``("motion", i)`` and ``("midplane", i)``, one lift per motion)."""
    index = {name: k for k, name in enumerate(condensed.names)}
    X = np.zeros((len(condensed.names), len(c.motions)))
    for s, j in enumerate(c.motions):
        X[index[("motion", j)], s] = 1.0
    R = condensed.forces(moduli, poissons, X)
    forces = {(i, j): float(R[index[("motion", i)], s]) for s, j in enumerate(c.motions) for i in c.motions}
    midplane = {(i, j): float(R[index[("midplane", i)], s]) for s, j in enumerate(c.motions) for i in c.midplane}
    return {"forces": forces, "midplane": midplane}


def solve_moduli(case: BondedPair, load: str, modulus_ratios, rtol: float = 1e-3, **options) -> list:
    """:func:`solve_cases` of ``case`` at each Ep/Eb of ``modulus_ratios`` (the rest of ``case`` fixed)."""
    from dataclasses import replace

    return solve_cases([replace(case, modulus_ratio=float(m)) for m in modulus_ratios], load, rtol, **options)


def solve_cases(cases, load: str, rtol: float = 1e-3, loaded_section: str = "free",
                element_order: int = 2, mesh_scale: float | None = None, ratio: float = 0.5, max_levels: int = 7,
                sizes: MeshSizes = MeshSizes(), max_dofs: int = AXISYMMETRIC_MAX_DOFS,
                allow_unconverged: bool = False, lateral: bool = True, errors: str = "raise") -> list:
    """:func:`solve` ``load`` of each of ``cases`` (one geometry; any moduli and Poisson ratios) on shared levels.

    As :func:`bondcontact.fem.axisymmetric.solve_cases`: one ladder for the geometry
    (:func:`~bondcontact.fem.refinement.refine_many`), each level meshed and assembled once (per material, at
    unit modulus and Lame part: every modulus and Poisson ratio) and solved for every case not yet accepted,
    until every case meets ``rtol`` or its budget is spent; each case's levels, values and estimate are those of
    :func:`solve` alone (to round-off: the moduli scale the assembled matrices instead of the element matrices;
    tests/test_fourier.py), except on levels large enough for the certified reduced basis of
    :mod:`bondcontact.fem.reduced` (within ``rtol/100``, the bound added to the estimate).
    With ``lateral``, bending and shear complete the lateral matrix on each modulus's finest level, as
    :func:`solve` does.  ``errors``: a ladder that does not converge raises (``"raise"``) or its
    :class:`~bondcontact.fem.result.ConvergenceError` takes its place in the list (``"return"``).
    """
    from .refinement import conclude_many, refine_many
    from .result import ConvergenceError

    check_choice("load", load, FOURIER_LOADS)
    rtol, cases, started, start = sweep_cases(cases, rtol, loaded_section, element_order, errors, mesh_scale)
    current: dict = {}
    matrices: dict = {}
    other = {"bending": "shear", "shear": "bending"}.get(load)

    def level_at_many(s: float, active: list) -> dict:
        level = current["level"] = _SharedLevel(cases[active[0]], load, s, element_order, loaded_section, sizes)
        level.sweep = (load, len(active), rtol)  # the class of each load is named after it
        level.swept = [cases[k] for k in active]
        t_mesh, t_assemble = level.am.meshing_time_s, level.stiffness.t_assemble_s
        out = {}
        active = sweep_order(level.reduced(load), cases, active)
        for n, k in enumerate(active):
            t1 = time.perf_counter()
            solved = level.solve(cases[k], (load,))  # the class of each load is named after it
            value, check_value = own_force(load, solved[load])
            out[k] = Level(mesh_scale=s, element_order=element_order, ndofs=int(level.stiffness.pattern.n),
                           value=value, check_value=check_value, min_scaled_jacobian=level.am.min_scaled_jacobian,
                           t_mesh_s=0.0 if n else t_mesh, t_assemble_s=0.0 if n else t_assemble,
                           t_solve_s=time.perf_counter() - t1,
                           info={"section_forces": level_info(solved), "reused": n > 0,
                                 **{key: solved[load][key] for key in REDUCED_KEYS if key in solved[load]}})
        return out

    def finish(k, ref) -> None:
        if lateral and other is not None:
            t0 = time.perf_counter()
            forces = {load: _forces_of(ref.levels[-1].info["section_forces"][load])}
            forces[other] = current["level"].solve(cases[k], (other,))[other]["forces"]
            matrices[k] = ({**lateral_summary(centre_height(cases[k]), forces["shear"], forces["bending"]),
                            "refined": f"{load} (its estimated_rel_error); the {other} entries: one solve on the "
                                       "same finest mesh"}, time.perf_counter() - t0)

    refs = refine_many(level_at_many, range(len(cases)), start, ratio, rtol, Budget(max_levels, max_dofs),
                       finish=finish)
    current.clear()
    out = conclude_many(refs, cases, errors, lambda c: f"{c.label()}, load={load}", model="axisymmetric",
                        loaded_section=loaded_section, started=started, allow_unconverged=allow_unconverged,
                        load=load)
    for k, result in enumerate(out):
        if k in matrices and not isinstance(result, ConvergenceError):
            result.lateral_stiffness_matrix, t_lateral = matrices[k]
            result.timings["solve_s"] += t_lateral
    return out


def _forces_of(info: dict) -> dict:
    """The ``forces`` dict of :func:`solve_class` back from :func:`level_info`'s ``"i,j"`` keys."""
    return {tuple(key.split(",")): v for key, v in info.items()}
