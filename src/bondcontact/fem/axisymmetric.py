r"""Axisymmetric linear elasticity of the bonded-sphere half model (scikit-fem).

Unknowns are :math:`(u_r, u_z)` on the :math:`(r, z)` section of
:mod:`bondcontact.fem.mesh2d`.  The strain has four components,

.. math::  \varepsilon = (\partial_r u_r,\ \partial_z u_z,\ u_r / r,\
           \partial_z u_r + \partial_r u_z),

and the bilinear form :math:`\int 2\pi r\, \sigma(u) : \varepsilon(v)\, dr\, dz`
is the virtual work of the whole body of revolution, so nodal reactions are
whole-body forces.  Boundary conditions: :math:`u_z = 0` on the mid-plane (the
mirror symmetry), :math:`u_z = -u` on the loaded section with :math:`u_r`
free or clamped, :math:`u_r = 0` on the axis.  The normal force is the sum of
the prescribed dofs' reactions, and is cross-checked against the mid-plane's.

:func:`solve` refines the mesh by a constant ratio until the Richardson
estimate of the force's relative error is below ``rtol``.
"""

from __future__ import annotations

import time
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np

from ..case import BondedPair, check
from .condensed import condense, condense_sweep, functional
from .elements2d import LazyBasis, element, full_basis, lame_element_parts, scalar_operators
from .linalg import Constrained, Parts, Pattern
from .mesh2d import MAX_MESH_SCALE, MeshSizes, mesh_half_model
from .mesh_reuse import sweep_mesh
from .mesher import check_jacobians, intorder
from .reduced import for_sweep, reduced_info, sweep_order
from .refinement import Budget, conclude, conclude_many, refine, refine_many
from .result import ELEMENT_ORDERS, LOADED_SECTIONS, FEResult, Level, check_choice

__all__ = ["axisymmetric_elasticity", "elasticity_matrix", "strain_operators", "element_stiffness", "Stiffness",
           "LAME_MATRICES", "lame", "spread", "lame_parts", "assemble", "element", "dirichlet", "solve_mesh",
           "LevelCache", "LEVELS", "solve_level", "solve", "solve_moduli", "solve_cases", "sweep_cases", "geometry",
           "SWEPT_FIELDS", "MAX_DOFS", "intorder", "LazyBasis", "full_basis", "scalar_operators", "lame_element_parts"]


def axisymmetric_elasticity(E: float, nu: float):
    """The bilinear form of axisymmetric linear elasticity, weighted by 2*pi*r."""
    from skfem import BilinearForm
    from skfem.models.elasticity import lame_parameters

    lam, mu = lame_parameters(E, nu)

    def strain(w, r):
        return (w.grad[0][0], w.grad[1][1], w[0] / r, w.grad[0][1] + w.grad[1][0])

    @BilinearForm
    def form(u, v, p):
        r = p.x[0]
        err, ezz, ett, grz = strain(u, r)
        vrr, vzz, vtt, vrz = strain(v, r)
        tr = err + ezz + ett
        work = (lam * tr + 2 * mu * err) * vrr + (lam * tr + 2 * mu * ezz) * vzz \
            + (lam * tr + 2 * mu * ett) * vtt + mu * grz * vrz
        return 2.0 * np.pi * r * work

    return form


def dirichlet(basis, loaded_section: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Prescribed dofs of the normal load, from the named boundaries: (all of them, loaded u_z, mid-plane u_z).

    u_z on ``loaded`` (the load) and ``midplane`` (the mirror symmetry), u_r on
    ``axis``, and u_r on ``loaded`` too when it is clamped.
    """
    def dofs(name, c):  # a LazyBasis reads them off its numbering: scikit-fem's views' arrays
        return basis.component_dofs(name, c) if isinstance(basis, LazyBasis) else basis.get_dofs(name).all(f"u^{c + 1}")

    loaded_z, mid_z = dofs("loaded", 1), dofs("midplane", 1)
    fixed = [loaded_z, mid_z, dofs("axis", 0)]
    if loaded_section == "clamped":
        fixed.append(dofs("loaded", 0))
    return np.unique(np.concatenate(fixed)), loaded_z, mid_z


def elasticity_matrix(E: float, nu: float) -> np.ndarray:
    """The 4x4 matrix D of :func:`axisymmetric_elasticity`: stress = D strain, strain (e_rr, e_zz, e_tt, g_rz)."""
    from skfem.models.elasticity import lame_parameters

    lam, mu = lame_parameters(E, nu)
    D = np.full((3, 3), lam) + 2.0 * mu * np.eye(3)
    return np.block([[D, np.zeros((3, 1))], [np.zeros((1, 3)), np.full((1, 1), mu)]])


def strain_operators(basis) -> tuple[np.ndarray, np.ndarray]:
    """``(B, W)``: the strain of each local basis function (nel, nqp, 4, nloc) and the weights 2 pi r dx (nel, nqp).

    The strain is :func:`axisymmetric_elasticity`'s, evaluated on scikit-fem's
    basis (its shape functions, isoparametric mapping and quadrature).
    """
    r = np.asarray(basis.global_coordinates()[0])
    B = np.empty((*r.shape, 4, basis.Nbfun))
    for i, (phi,) in enumerate(basis.basis):
        g = phi.grad
        B[..., 0, i], B[..., 1, i], B[..., 2, i], B[..., 3, i] = g[0][0], g[1][1], phi[0] / r, g[0][1] + g[1][0]
    return B, 2.0 * np.pi * r * basis.dx


def element_stiffness(B: np.ndarray, W: np.ndarray, D: np.ndarray) -> np.ndarray:
    """Element matrices (nel, nloc, nloc): the quadrature of W B^T D B, the form :func:`axisymmetric_elasticity`."""
    nel, nqp, ncomp, nloc = B.shape
    DBW = (D @ B) * W[:, :, None, None]
    return np.matmul(B.reshape(nel, nqp * ncomp, nloc).transpose(0, 2, 1), DBW.reshape(nel, nqp * ncomp, nloc))


#: ``(D_lambda, D_mu)``: :func:`elasticity_matrix` is ``lambda D_lambda + mu D_mu`` (the Lame constants'
#: parts, each positive semi-definite), so a mesh assembled once per part serves every (E, nu)
LAME_MATRICES = (np.pad(np.ones((3, 3)), ((0, 1), (0, 1))), np.diag([2.0, 2.0, 2.0, 1.0]))


def lame(E: float, nu: float) -> tuple[float, float]:
    """The Lame constants ``(lambda, mu)`` of ``(E, nu)`` (scikit-fem's formula, as :func:`elasticity_matrix`)."""
    from skfem.models.elasticity import lame_parameters

    return lame_parameters(E, nu)


@dataclass
class Stiffness:
    """The stiffness of a mesh per material subdomain and Lame constant, on one sparsity pattern.

    Isotropic linear elasticity is linear in each material's two Lame constants,
    ``K = sum_m (lambda_m K_m^lambda + mu_m K_m^mu)`` with every part positive
    semi-definite, so a mesh is assembled once and every choice of moduli and
    Poisson ratios on it is a weighted sum of data arrays (:meth:`data`).
    """

    basis: object  # None once the level is cached
    pattern: Pattern
    parts: Parts  # (subdomain, "lambda" or "mu") -> CSR data of the part
    poissons: dict[str, float]  # each subdomain's Poisson ratio when :meth:`data` is not given one
    min_jacobian: float
    t_assemble_s: float

    def coefficients(self, moduli: dict[str, float], poissons: dict[str, float] | None = None) -> dict:
        """``(subdomain, part) -> coefficient`` of ``moduli`` (subdomain -> E) at ``poissons`` (default
        :attr:`poissons`)."""
        poissons = self.poissons if poissons is None else poissons
        out = {}
        for name, E in moduli.items():
            out[(name, "lambda")], out[(name, "mu")] = lame(E, poissons[name])
        return out

    def data(self, moduli: dict[str, float], poissons: dict[str, float] | None = None) -> np.ndarray:
        """The data array of ``K`` at ``moduli`` (subdomain -> E) and ``poissons`` (default :attr:`poissons`)."""
        return self.parts.combine(self.coefficients(moduli, poissons))


def spread(new: dict, old: dict) -> float | None:
    """A bound on the spectral spread of ``F^-1 K`` (largest over smallest eigenvalue) for ``K`` and ``F`` with the
    :meth:`Stiffness.coefficients` ``new`` and ``old`` of the same positive semi-definite parts (a Rayleigh
    quotient of two positive sums lies between the smallest and the largest ratio of their coefficients);
    None if a part is in one and not the other (a Poisson ratio of 0 has no lambda part)."""
    ratios = []
    for key, c in new.items():
        if (c == 0.0) != (old[key] == 0.0):
            return None
        if c != 0.0:
            ratios.append(c / old[key])
    return max(ratios) / min(ratios)


def assemble(mesh, poissons: dict[str, float], element_order: int = 2) -> Stiffness:
    """Check the Jacobians and assemble :class:`Stiffness` of ``mesh`` (its two Lame parts per subdomain);
    ``poissons``: subdomain -> the Poisson ratio :meth:`Stiffness.data` takes when it is given none.

    The element matrices are :func:`lame_element_parts`' (the form :func:`axisymmetric_elasticity` on
    scikit-fem's basis and quadrature, to round-off); the basis is a :class:`LazyBasis`."""
    t0 = time.perf_counter()
    q = intorder(element_order)
    elements = np.concatenate([mesh.subdomains[name] for name in poissons])
    least = check_jacobians(mesh, q, elements, " and ".join(f"{name} subdomain" for name in poissons))
    basis = LazyBasis(mesh, element_order)
    pattern = Pattern(basis.element_dofs, basis.N)
    K_lam, K_mu = lame_element_parts(*scalar_operators(mesh, element_order, q))
    parts = Parts([(name, part) for name in poissons for part in ("lambda", "mu")], pattern.nnz)
    for name in poissons:
        sub = mesh.subdomains[name]
        parts.set((name, "lambda"), pattern.assemble(K_lam[sub], sub))
        parts.set((name, "mu"), pattern.assemble(K_mu[sub], sub))
    return Stiffness(basis, pattern, parts.freeze(), dict(poissons), least, time.perf_counter() - t0)


def lame_parts(pattern: Pattern, B: np.ndarray, W: np.ndarray, subdomains: dict, matrices) -> Parts:
    """``(subdomain, "lambda" | "mu") -> data``: each subdomain's elements' quadrature of W B^T D B for each
    of ``matrices`` ``(D_lambda, D_mu)``, summed into ``pattern`` (read-only: shared by every solve)."""
    parts = Parts([(name, part) for name in subdomains for part in ("lambda", "mu")], pattern.nnz)
    for name, elements in subdomains.items():
        for part, D in zip(("lambda", "mu"), matrices):
            if D.any():
                parts.set((name, part), pattern.assemble(element_stiffness(B[elements], W[elements], D), elements))
    return parts.freeze()


def _solve(stiffness: Stiffness, constrained: Constrained, moduli: dict[str, float], u: float, loaded_z, mid_z,
           poissons: dict[str, float] | None = None, reduced=None):
    """Solve one load on an assembled mesh: ``(force, midplane_force, x, t_solve)`` (by ``reduced``, a
    :class:`~bondcontact.fem.reduced.ReducedBasis` of the level, if given)."""
    t0 = time.perf_counter()
    x = np.zeros(stiffness.pattern.n)
    x[loaded_z] = -u
    if reduced is not None:
        x, reaction = reduced.solve_many(stiffness.coefficients(moduli, poissons), [x])[0]
    else:
        x, reaction = constrained.solve(stiffness.data(moduli, poissons), x)
    return -float(np.sum(reaction[loaded_z])), float(np.sum(reaction[mid_z])), x, time.perf_counter() - t0


def solve_mesh(mesh, materials: dict[str, tuple[float, float]], u: float, element_order: int = 2,
               loaded_section: str = "free"):
    """Solve the displacement problem on a mesh with named subdomains and boundaries.

    ``materials`` maps subdomain names to ``(E, nu)``.  The boundaries
    ``loaded`` (u_z = -u), ``midplane`` (u_z = 0) and ``axis`` (u_r = 0) must
    exist.  Returns ``(force, midplane_force, basis, x, t_assemble, t_solve)``
    with forces in N (whole body of revolution).
    """
    check_choice("loaded_section", loaded_section, LOADED_SECTIONS)
    stiffness = assemble(mesh, {name: nu for name, (_, nu) in materials.items()}, element_order)
    D, loaded_z, mid_z = dirichlet(stiffness.basis, loaded_section)
    force, midplane_force, x, t_solve = _solve(stiffness, Constrained(stiffness.pattern, D),
                                               {name: E for name, (E, _) in materials.items()}, u, loaded_z, mid_z)
    return force, midplane_force, full_basis(stiffness.basis), x, stiffness.t_assemble_s, t_solve


class AssembledLevel:
    """What a mesh level costs once and every modulus on it reuses: its mesh, stiffness, constraints (the
    :class:`Constrained` solver, or the prescribed dofs it is made of when first asked for) and the dofs of the
    two reactions; a sweep's reduced basis (:mod:`bondcontact.fem.reduced`) or condensed solver
    (:mod:`bondcontact.fem.condensed`, which ``condense()`` makes: None where it does not apply), if it uses one."""

    def __init__(self, mesh, stiffness: Stiffness, constrained, loaded_z, mid_z, reduced=None, condense=None):
        self.mesh, self.stiffness, self._constrained = mesh, stiffness, constrained
        self.loaded_z, self.mid_z, self.reduced, self.condense, self.condensed = loaded_z, mid_z, reduced, condense, None

    @property
    def constrained(self) -> Constrained:
        if not isinstance(self._constrained, Constrained):
            self._constrained = Constrained(self.stiffness.pattern, self._constrained)
        return self._constrained


def build_level(case: BondedPair, mesh_scale: float, element_order: int, loaded_section: str, sizes) -> AssembledLevel:
    """Mesh (:mod:`~bondcontact.fem.mesh_reuse`), assemble (per material and Lame part) and constrain a level."""
    clamped = loaded_section == "clamped"
    am = sweep_mesh(mesh_half_model, geometry(case), case, mesh_scale, element_order, sizes, clamped)
    stiffness = assemble(am.mesh, {"sphere": case.poisson, "bond": case.poisson_bond}, element_order)
    D, loaded_z, mid_z = dirichlet(stiffness.basis, loaded_section)
    edofs, subdomains = stiffness.basis.element_dofs, {name: am.mesh.subdomains[name] for name in stiffness.poissons}
    n = stiffness.pattern.n
    return AssembledLevel(am, stiffness, D, loaded_z, mid_z, condense=lambda: condense(
        stiffness.pattern, stiffness.parts, edofs, subdomains, D,
        {"loaded": functional(n, loaded_z), "midplane": functional(n, mid_z)}, lame))


class LevelCache:
    """Assembled mesh levels of this process, by CAD kernel, factorisation, geometry, mesh scale, order, section
    and sizes.

    A level does not depend on the moduli, the Poisson ratios (it is assembled per Lame part) or the overlap, so
    a sweep over them on one geometry meshes and assembles each level once; every case then runs the one
    refinement loop on the cached levels and gets exactly what it would get alone (the same arrays).  At most
    ``max_dofs`` dofs are kept, least recently used first out: about 3 kB per dof with the Lame parts and a
    CHOLMOD factor (the process's resident memory grew by 3.1 and 3.3 kB per dof for normal-load levels of
    31k and 120k dofs, their arrays 0.9 kB), so 0.6-0.7 GB at the default.
    """

    def __init__(self, max_dofs: int = 200_000, build=None):
        self.max_dofs = max_dofs
        #: (case, mesh_scale, element_order, loaded_section, sizes) -> AssembledLevel (default: the half model's)
        self.build = build_level if build is None else build
        self._levels: OrderedDict = OrderedDict()
        self.hits = self.misses = 0

    @staticmethod
    def key(case: BondedPair, mesh_scale: float, element_order: int, loaded_section: str, sizes) -> tuple:
        from . import linalg, mesh2d

        # the CAD kernel makes another mesh, and a level holds its solver: a level cached under one kernel or
        # factorisation is not another's; the materials are not in the key (every solve on a level passes its own)
        return (mesh2d.KERNEL, linalg.FACTORISATION, geometry(case), float(mesh_scale), element_order, loaded_section,
                sizes)

    def get(self, case: BondedPair, mesh_scale: float, element_order: int, loaded_section: str, sizes):
        """``(level, reused)``: the assembled level, and whether it came from the cache."""
        key = self.key(case, mesh_scale, element_order, loaded_section, sizes)
        if key in self._levels:
            self._levels.move_to_end(key)
            self.hits += 1
            return self._levels[key], True
        self.misses += 1
        level = self.build(case, mesh_scale, element_order, loaded_section, sizes)
        # what a solve does not need stays out of the cache (the basis' fields are ~1 kB per dof)
        level.stiffness.basis = None
        level.mesh.mesh.__dict__.pop("_cached_mapping", None)
        n = level.stiffness.pattern.n
        if n <= self.max_dofs:
            self._levels[key] = level
            while sum(lv.stiffness.pattern.n for lv in self._levels.values()) > self.max_dofs:
                self._levels.popitem(last=False)
        return level, False

    def clear(self) -> None:
        self._levels.clear()


#: The process's cache of assembled levels (:func:`solve_level` uses it unless given ``cache=None``).
LEVELS = LevelCache()


def solve_level(
    case: BondedPair,
    mesh_scale: float = 1.0,
    element_order: int = 2,
    loaded_section: str = "free",
    sizes: MeshSizes = MeshSizes(),
    return_fields: bool = False,
    cache: LevelCache | None = LEVELS,
):
    """Mesh, assemble and solve one level; return a :class:`~bondcontact.fem.result.Level` (and the basis and solution if asked).

    The mesh and its per-material stiffness come from ``cache`` when this
    geometry's level was assembled before in this process (then the level's
    ``t_mesh_s`` and ``t_assemble_s`` are 0 and ``info["reused"]`` is true).
    """
    check_choice("loaded_section", loaded_section, LOADED_SECTIONS)
    check_choice("element_order", element_order, ELEMENT_ORDERS)
    level, reused = (cache or LevelCache(max_dofs=0)).get(case, mesh_scale, element_order, loaded_section, sizes)
    out, x = _solve_assembled(level, reused, case, mesh_scale, element_order, with_x=return_fields)
    if return_fields:
        from skfem import Basis

        am = level.mesh
        basis = (Basis(am.mesh, element(element_order), intorder=intorder(element_order))
                 if level.stiffness.basis is None else full_basis(level.stiffness.basis))
        return out, basis, x
    return out


def _solve_assembled(level: AssembledLevel, reused: bool, case: BondedPair, mesh_scale: float, element_order: int,
                     with_x: bool = False):
    """``(Level, x)``: the moduli and overlap of ``case`` solved on an assembled ``level`` (by its condensed
    solver if it has one, then ``x`` is None, unless ``with_x``)."""
    am, stiffness = level.mesh, level.stiffness
    moduli, poissons = {"sphere": case.Ep, "bond": case.Eb}, {"sphere": case.poisson, "bond": case.poisson_bond}
    if level.condensed is not None and not with_x:
        t0 = time.perf_counter()
        out = level.condensed.reactions(moduli, poissons, {"loaded": -case.u})
        force, midplane_force, x, t_sol = -out["loaded"], out["midplane"], None, time.perf_counter() - t0
    else:
        force, midplane_force, x, t_sol = _solve(stiffness, level.constrained, moduli, case.u, level.loaded_z,
                                                 level.mid_z, poissons, level.reduced)
    out = Level(mesh_scale=mesh_scale, element_order=element_order, ndofs=int(stiffness.pattern.n), value=force,
                check_value=midplane_force, min_scaled_jacobian=am.min_scaled_jacobian,
                t_mesh_s=0.0 if reused else am.meshing_time_s,
                t_assemble_s=0.0 if reused else stiffness.t_assemble_s, t_solve_s=t_sol,
                info={"reused": reused, **reduced_info(level.reduced)})
    return out, x


#: Refinement stops before a level predicted (from the growth between the last two levels) to pass this
#: many dofs. With the direct solver a level of 430k P2 dofs took 45 s, one of 580k 4 min and 4 GB
#: (2 cores; lambda = 1, Ep/Eb = 1e-3, Lc/Rp = 0.001, the case that hits it: results/tables/extremes.md).
MAX_DOFS = 500_000


def solve(
    case: BondedPair,
    rtol: float = 1e-3,
    loaded_section: str = "free",
    element_order: int = 2,
    mesh_scale: float | None = None,
    ratio: float = 0.5,
    max_levels: int = 7,
    sizes: MeshSizes = MeshSizes(),
    max_dofs: int = MAX_DOFS,
    allow_unconverged: bool = False,
    level=None,
    model: str = "axisymmetric",
) -> FEResult:
    """Refine until the estimated relative error of the force is below ``rtol`` (:func:`~bondcontact.fem.refinement.refine`).

    Mesh levels have scales ``s0, s0*ratio, s0*ratio**2, ...`` (``s0`` =
    :data:`~bondcontact.fem.mesh2d.MAX_MESH_SCALE` unless given).  The reported
    force is the finest level's, the extrapolated value beside it.  ``level`` (default
    :func:`solve_level`) and ``model`` let the full pair
    (:func:`bondcontact.fem.axisymmetric_pair.solve`) use the same ladder.  If
    refinement stops before the force is accepted,
    :class:`~bondcontact.fem.result.ConvergenceError` names the limit (with
    ``allow_unconverged=True`` the result is returned with ``converged=False``).
    """
    rtol = check("rtol", rtol)
    check_choice("loaded_section", loaded_section, LOADED_SECTIONS)
    check_choice("element_order", element_order, ELEMENT_ORDERS)
    started = time.perf_counter(), time.process_time()
    start = MAX_MESH_SCALE if mesh_scale is None else float(mesh_scale)
    level_at = solve_level if level is None else level
    ref = refine(lambda s: level_at(case, s, element_order, loaded_section, sizes), start, ratio, rtol,
                 Budget(max_levels, max_dofs))
    return conclude(ref, model=model, case=case, label=case.label(), loaded_section=loaded_section,
                    started=started, allow_unconverged=allow_unconverged)


#: the fields of a case that a sweep may vary on shared mesh levels: the materials and the overlap
SWEPT_FIELDS = ("particle_modulus", "modulus_ratio", "partner_modulus_ratio", "poisson", "poisson_bond",
                "partner_poisson", "overlap_ratio")


def geometry(case: BondedPair) -> tuple:
    """``case``'s fields but :data:`SWEPT_FIELDS`: what its mesh levels depend on."""
    from dataclasses import fields

    return tuple(getattr(case, f.name) for f in fields(case) if f.name not in SWEPT_FIELDS)


def sweep_cases(cases, rtol: float, loaded_section: str, element_order: int, errors: str, mesh_scale: float | None):
    """What every sweep on one geometry checks and starts from (:func:`solve_cases`,
    :func:`bondcontact.fem.fourier_moduli.solve_cases`): ``(rtol, cases, started, start)``, ``started`` the
    clocks and ``start`` the coarsest mesh scale.  A bad option, or cases that differ in more than
    :data:`SWEPT_FIELDS` (their levels would not be the same meshes), raise first."""
    from dataclasses import fields

    rtol = check("rtol", rtol)
    check_choice("loaded_section", loaded_section, LOADED_SECTIONS)
    check_choice("element_order", element_order, ELEMENT_ORDERS)
    check_choice("errors", errors, ("raise", "return"))
    cases = list(cases)
    if not cases:
        raise ValueError("a sweep needs at least one case")
    if any(geometry(c) != geometry(cases[0]) for c in cases):
        names = [f.name for f in fields(cases[0]) if f.name not in SWEPT_FIELDS]
        differ = [n for n in names if any(getattr(c, n) != getattr(cases[0], n) for c in cases)]
        raise ValueError(f"the cases of a sweep share their geometry: they differ in {', '.join(differ)}")
    started = time.perf_counter(), time.process_time()
    return rtol, cases, started, MAX_MESH_SCALE if mesh_scale is None else float(mesh_scale)


def solve_moduli(case: BondedPair, modulus_ratios, rtol: float = 1e-3, loaded_section: str = "free",
                 element_order: int = 2, mesh_scale: float | None = None, ratio: float = 0.5, max_levels: int = 7,
                 sizes: MeshSizes = MeshSizes(), max_dofs: int = MAX_DOFS, allow_unconverged: bool = False,
                 errors: str = "raise", build=None, solve_on=None, model: str = "axisymmetric") -> list:
    """:func:`solve` ``case`` at each Ep/Eb of ``modulus_ratios`` (the rest of ``case`` fixed) on shared levels:
    :func:`solve_cases` of those cases."""
    from dataclasses import replace

    return solve_cases([replace(case, modulus_ratio=float(m)) for m in modulus_ratios], rtol, loaded_section,
                       element_order, mesh_scale, ratio, max_levels, sizes, max_dofs, allow_unconverged, errors,
                       build, solve_on, model)


def solve_cases(cases, rtol: float = 1e-3, loaded_section: str = "free", element_order: int = 2,
                mesh_scale: float | None = None, ratio: float = 0.5, max_levels: int = 7,
                sizes: MeshSizes = MeshSizes(), max_dofs: int = MAX_DOFS, allow_unconverged: bool = False,
                errors: str = "raise", build=None, solve_on=None, model: str = "axisymmetric") -> list:
    """:func:`solve` each of ``cases`` -- one geometry, any moduli and Poisson ratios (:data:`SWEPT_FIELDS`) --
    on shared levels.

    One refinement ladder for the geometry (:func:`~bondcontact.fem.refinement.refine_many`): each level is
    meshed and assembled once (per material and Lame part: every modulus and Poisson ratio) and solved
    for every case whose own ladder has not yet been accepted; refinement goes on until every case meets
    ``rtol`` (or its budget is spent).  A level where it pays is condensed onto the materials' interface
    (:func:`~bondcontact.fem.condensed.condense_sweep`): each case is a dense solve, its values the direct
    solve's to round-off (tests/test_condensed.py).  Otherwise, on levels of fewer
    than :data:`~bondcontact.fem.reduced.REDUCED_MIN_NNZ` nonzeros each result is what :func:`solve` gives for that
    case alone, bit for bit (tests/test_speed.py); on larger ones the cases are solved in a certified reduced
    basis (:mod:`bondcontact.fem.reduced`: within ``rtol/100``, the bound added to the estimate), unless
    ``BONDCONTACT_REDUCED_BASIS=off``.  Only one level is held at a time.
    A ladder that does not converge raises its :class:`~bondcontact.fem.result.ConvergenceError`
    (``errors="raise"``) or takes its place in the list (``errors="return"``), unless ``allow_unconverged``.
    ``build`` (default :func:`build_level`), ``solve_on`` (default the half model's
    solve of an assembled level) and ``model`` let the full pair
    (:func:`bondcontact.fem.axisymmetric_pair.solve_moduli`) sweep on the same ladder.
    """
    solve_on = _solve_assembled if solve_on is None else solve_on
    rtol, cases, started, start = sweep_cases(cases, rtol, loaded_section, element_order, errors, mesh_scale)
    build = build_level if build is None else build
    holder = LevelCache(max_dofs=0, build=build)  # stores nothing: the level is held here, one at a time

    def level_at_many(s: float, active: list) -> dict:
        level, _ = holder.get(cases[active[0]], s, element_order, loaded_section, sizes)
        if level.condense is not None:  # the half model's as before, also on levels it would reduce
            level.condensed = condense_sweep(level.condense, level.stiffness.pattern, [cases[k] for k in active],
                                             reduced_levels=build is build_level)
        level.reduced = None if level.condensed is not None else for_sweep(
            level.constrained, level.stiffness.pattern, level.stiffness.parts, LAME_MATRICES, len(active), rtol)
        active = sweep_order(level.reduced, cases, active)
        return {k: solve_on(level, n > 0, cases[k], s, element_order)[0] for n, k in enumerate(active)}

    refs = refine_many(level_at_many, range(len(cases)), start, ratio, rtol, Budget(max_levels, max_dofs))
    return conclude_many(refs, cases, errors, lambda c: c.label(), model=model,
                         loaded_section=loaded_section, started=started, allow_unconverged=allow_unconverged)
