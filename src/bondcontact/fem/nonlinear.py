r"""Finite-strain axisymmetric model of the bonded-sphere half model (total Lagrangian, Newton).

The mesh, boundaries and boundary conditions are those of
:mod:`bondcontact.fem.axisymmetric`: :math:`u_z = 0` on ``midplane``,
:math:`u_z = -u` on ``loaded`` (:math:`u_r` free or clamped), :math:`u_r = 0`
on ``axis``.  Kinematics are exact: with the displacement gradient
:math:`H` on the reference section :math:`(R, Z)`,

.. math::  F = \begin{pmatrix} 1 + \partial_R u_r & \partial_Z u_r & 0 \\
           \partial_R u_z & 1 + \partial_Z u_z & 0 \\ 0 & 0 & 1 + u_r/R \end{pmatrix},

and the residual :math:`\int 2\pi R\, P(F) : \delta F(v)\, dR\, dZ` is the
virtual work of the whole body of revolution (so reactions are whole-body
forces, as in the linear model), with its exact tangent
:math:`\int 2\pi R\, \delta F(v) : \mathbb{A} : \delta F(\Delta u)`.

The material laws and their cylinder-limit closed forms are in :mod:`bondcontact.fem.hyperelastic`
(re-exported here).

Newton-Raphson with load stepping: each step prescribes an increment of the
loaded section's displacement through the current tangent (a consistent
predictor), then corrects until the residual on the free dofs is below
``tol_residual`` times the norm of the reactions *and* the energy of the
last correction, :math:`|\Delta u \cdot R|`, is below ``tol_energy`` times
the work done on the loaded section.  A correction that would turn an
element inside out (:math:`J \le 0` at a quadrature point) is halved.  A step
that does not converge in ``max_iterations`` (or diverges) is retried with
half the increment; when the increment falls below ``max_step_ratio /
2**max_cuts`` the path has reached a limit point and :class:`LimitPointError`
names the case, the overlap reached and the most compressed point.  No result
is returned silently.

Limit points are real for the paper's Fig. 9 case: finite strain concentrates
at the bimaterial corner where the bond's edge meets the sphere, and on fine
meshes the sphere elements there collapse (the free surface next to the
bond's edge is drawn around it, a fold that would need the self-contact this
model does not have).  See :func:`bondcontact.studies.fig9.curve_dataset` and the README.
"""

from __future__ import annotations

import functools
import math
import time
from dataclasses import dataclass, field, replace

import numpy as np

from ..case import BondedPair, ParameterError, check
from .hyperelastic import (LAWS, NewtonError, check_law, displacement_gradient, green_lagrange_strain,
                           jacobian_minus_one, neo_hookean, rate_form_cylinder_force, saint_venant_kirchhoff,
                           uniaxial_cylinder_force)
from .mesh2d import MeshSizes, mesh_half_model
from .mesher import check_jacobians
from .refinement import Budget, conclude, refine
from .result import LOADED_SECTIONS, FEResult, Level, check_choice

__all__ = ["NewtonError", "LimitPointError", "neo_hookean", "saint_venant_kirchhoff", "LAWS", "check_law",
           "HalfModel", "NewtonStep", "ForceDisplacement", "solve", "force_displacement", "check_path",
           "uniaxial_cylinder_force", "rate_form_cylinder_force", "green_lagrange_strain", "MAX_STEP_RATIO",
           "TOL_RESIDUAL", "TOL_ENERGY"]

#: default Newton tolerances: residual relative to the reactions, energy relative to the work done.
TOL_RESIDUAL = 1e-8
TOL_ENERGY = 1e-12
MAX_ITERATIONS = 10
#: largest number of halvings of a Newton correction that would turn an element inside out.
MAX_HALVINGS = 8
#: default largest overlap increment per load step, in units of Rp.
MAX_STEP_RATIO = 0.01
#: most halvings of a load step that fails before giving up.
MAX_CUTS = 6


class LimitPointError(NewtonError):
    """The loading path cannot be continued: no load step beyond ``overlap_ratio`` converges."""

    def __init__(self, message: str, overlap_ratio: float):
        super().__init__(message)
        self.overlap_ratio = overlap_ratio


@functools.cache
def _forms():
    from skfem import BilinearForm, LinearForm

    @LinearForm
    def internal_force(v, w):
        r = w.x[0]
        return 2.0 * np.pi * r * np.einsum("a...,a...->...", w.P, displacement_gradient(v, r))

    @BilinearForm
    def tangent(du, v, w):
        r = w.x[0]
        dv, dd = displacement_gradient(v, r), displacement_gradient(du, r)
        return 2.0 * np.pi * r * np.einsum("a...,ab...,b...->...", dv, w.A, dd)

    return internal_force, tangent


# ---------------------------------------------------------------------------
# the discrete model and Newton's method

@dataclass
class NewtonStep:
    """One load step: the overlap reached and Newton's history."""

    overlap_ratio: float
    residuals: list[float]  # ||R_free|| / ||R_prescribed|| after each iteration
    energies: list[float]  # |du . R| of each correction, relative to the work done on the loaded section
    damping: list[float]  # factor the correction was scaled by to keep J > 0 (1: a full Newton step)
    cuts: int = 0  # failed attempts with a larger increment before this step converged

    @property
    def iterations(self) -> int:
        return len(self.residuals)


class HalfModel:
    """The meshed half model of one case, with its materials and prescribed dofs."""

    def __init__(self, case: BondedPair, mesh_scale: float = 1.0, element_order: int = 2,
                 loaded_section: str = "free", sizes: MeshSizes = MeshSizes(), law: str = "neo_hookean",
                 fillet_ratio: float = 0.0):
        from skfem import Basis
        from skfem.models.elasticity import lame_parameters

        # here, not at import: the Fig. 9 tables and the merge of its paths import this module for its
        # constants, and the axisymmetric model brings scipy.sparse (0.15-0.3 s of each such job's start-up)
        from .axisymmetric import dirichlet, element, intorder

        check_choice("loaded_section", loaded_section, LOADED_SECTIONS)
        self.case = case
        self.loaded_section = loaded_section
        self.law = check_law(law)
        self.fillet_ratio = float(fillet_ratio)
        self.am = mesh_half_model(case, mesh_scale, element_order, sizes,
                                  grade_loaded_edge=(loaded_section == "clamped"), fillet_ratio=fillet_ratio)
        t0 = time.perf_counter()
        mesh = self.am.mesh
        elem, q = element(element_order), intorder(element_order)
        self.basis = Basis(mesh, elem, intorder=q)
        self.materials = []
        for name, E, nu in (("sphere", case.Ep, case.poisson), ("bond", case.Eb, case.poisson_bond)):
            check_jacobians(mesh, q, mesh.subdomains[name], f"{name} subdomain")
            sub = Basis(mesh, elem, intorder=q, elements=mesh.subdomains[name])
            self.materials.append((name, sub, *lame_parameters(E, nu)))
        self.D, self.loaded_z, self.mid_z = dirichlet(self.basis, loaded_section)
        self.I = np.setdiff1d(np.arange(self.basis.N), self.D)
        self.t_setup = time.perf_counter() - t0
        self.t_assemble = 0.0
        self.t_solve = 0.0

    @property
    def ndofs(self) -> int:
        return int(self.basis.N)

    def assemble(self, x: np.ndarray, matrix: bool = True):
        """Internal force vector f(x) (the residual; reactions on prescribed dofs) and, if asked, its tangent."""
        internal_force, tangent = _forms()
        t0 = time.perf_counter()
        f, K = np.zeros(self.basis.N), None
        for name, sub, lam, mu in self.materials:
            H = displacement_gradient(sub.interpolate(x), sub.default_parameters()["x"][0])
            try:
                P, A, _ = LAWS[self.law](H, lam, mu)
            except NewtonError as exc:
                raise NewtonError(f"{exc} (in the {name})") from None
            f += internal_force.assemble(sub, P=P)
            if matrix:
                Ki = tangent.assemble(sub, A=A)
                K = Ki if K is None else K + Ki
        self.t_assemble += time.perf_counter() - t0
        return (f, K.tocsr()) if matrix else f

    def _solve(self, K, b, dx):
        from skfem import condense, solve as sk_solve

        t0 = time.perf_counter()
        out = sk_solve(*condense(K, b, x=dx, D=self.D))
        self.t_solve += time.perf_counter() - t0
        return out

    def linear(self, u: float) -> tuple[np.ndarray, float]:
        """The small-strain solution at loaded-section displacement ``u`` and its force (the tangent at u = 0)."""
        x0 = np.zeros(self.basis.N)
        _, K = self.assemble(x0)
        dx = x0.copy()
        dx[self.loaded_z] = -u
        x = self._solve(K, np.zeros_like(x0), dx)
        return x, self.force(K @ x)

    def force(self, f: np.ndarray) -> float:
        """Compressive force on the loaded section from the nodal internal forces (whole body)."""
        return -float(np.sum(f[self.loaded_z]))

    def midplane_force(self, f: np.ndarray) -> float:
        return float(np.sum(f[self.mid_z]))

    def step(self, x: np.ndarray, u: float, tol_residual: float = TOL_RESIDUAL, tol_energy: float = TOL_ENERGY,
             max_iterations: int = MAX_ITERATIONS) -> tuple[np.ndarray, np.ndarray, NewtonStep]:
        """Newton from the equilibrium ``x`` to loaded-section displacement ``u``; returns (x, f(x), history).

        A correction that would turn an element inside out is halved until it
        does not (at most :data:`MAX_HALVINGS` times); near the solution the
        full step is always taken, so convergence stays quadratic.
        """
        x = x.copy()
        f, K = self.assemble(x)
        record = NewtonStep(2.0 * u / self.case.Rp, [], [], [])
        for _ in range(max_iterations):
            prescribed = np.zeros_like(x)
            prescribed[self.loaded_z] = -u - x[self.loaded_z]  # all of it at the first iteration, then 0
            correction = self._solve(K, -f, prescribed)
            energy = abs(correction @ (K @ correction))  # |du . R|: the work of the out-of-balance force
            alpha, assembled = self._admissible_step(x, correction)
            if alpha == 0.0:
                raise NewtonError(f"{assembled} at iteration {record.iterations + 1}, even with the correction "
                                  f"scaled by {0.5 ** MAX_HALVINGS:g}, for {self._label(record)}")
            f, K = assembled
            x += alpha * correction
            scale, work = np.linalg.norm(f[self.D]), abs(f[self.D] @ x[self.D])
            record.residuals.append(float(np.linalg.norm(f[self.I]) / scale) if scale > 0 else 0.0)
            record.energies.append(float(energy / work) if work > 0 else 0.0)
            record.damping.append(alpha)
            if alpha == 1.0 and record.residuals[-1] <= tol_residual and record.energies[-1] <= tol_energy:
                return x, f, record
            r = record.residuals
            if len(r) >= 4 and r[-1] > r[-2] > r[-3] and r[-1] > 100.0 * tol_residual:
                break  # diverging: give up early, the load step will be cut
        raise NewtonError(
            f"Newton did not converge in {record.iterations} iterations for {self._label(record)}; "
            f"relative residuals {', '.join(f'{r:.2e}' for r in record.residuals)}"
        )

    def _admissible_step(self, x, d) -> tuple[float, object]:
        """Largest of 1, 1/2, 1/4, ... (at most :data:`MAX_HALVINGS` halvings) keeping J > 0, with f and K there."""
        alpha, reason = 1.0, None
        for _ in range(MAX_HALVINGS + 1):
            try:
                return alpha, self.assemble(x + alpha * d)
            except NewtonError as exc:
                alpha, reason = 0.5 * alpha, exc
        return 0.0, reason

    def _label(self, record: NewtonStep) -> str:
        case = replace(self.case, overlap_ratio=record.overlap_ratio)
        return f"{case.label()}, {self.where()}"

    def where(self) -> str:
        """The model's options, for messages: loaded section, mesh scale, and the law and fillet if not defaults."""
        extra = "" if self.law == "neo_hookean" else f", law {self.law}"
        extra += f", fillet_ratio={self.fillet_ratio:g}" if self.fillet_ratio else ""
        return f"loaded section {self.loaded_section}, mesh_scale={self.am.mesh_scale:g}{extra}"

    def max_strain(self, x: np.ndarray) -> dict[str, float]:
        """Largest |principal Green-Lagrange strain| over the quadrature points, per material."""
        out = {}
        for name, sub, _, _ in self.materials:
            E = green_lagrange_strain(displacement_gradient(sub.interpolate(x), sub.default_parameters()["x"][0]))
            mean, half = 0.5 * (E[0, 0] + E[1, 1]), 0.5 * (E[0, 0] - E[1, 1])
            radius = np.hypot(half, E[0, 1])
            out[name] = float(max(np.max(np.abs(mean + radius)), np.max(np.abs(mean - radius)),
                                  np.max(np.abs(E[2, 2]))))
        return out

    def most_compressed(self, x: np.ndarray) -> tuple[float, float, float, str]:
        """Smallest J over the quadrature points, where it is (r/Rp, z/Rp), and in which material."""
        worst = (math.inf, math.nan, math.nan, "")
        for name, sub, lam, mu in self.materials:
            X = sub.default_parameters()["x"]
            J = 1.0 + jacobian_minus_one(displacement_gradient(sub.interpolate(x), X[0]))
            i = np.unravel_index(np.argmin(J), J.shape)
            if J[i] < worst[0]:
                worst = (float(J[i]), float(X[0][i] / self.case.Rp), float(X[1][i] / self.case.Rp), name)
        return worst

    def ramp(self, overlap_ratios, max_step_ratio: float = MAX_STEP_RATIO, max_cuts: int = MAX_CUTS,
             x: np.ndarray | None = None, **newton):
        """Continue along the loading path through ``overlap_ratios`` (increasing), at most ``max_step_ratio`` per step.

        A load step whose Newton iteration fails is retried from the last
        equilibrium with half the increment; the increment grows back
        (doubling, up to ``max_step_ratio``) after each step that converges.
        When it would fall below ``max_step_ratio / 2**max_cuts`` the path is
        taken to end at a limit point and :class:`LimitPointError` is raised.
        Yields ``(overlap_ratio, x, f, steps)`` at each requested overlap,
        ``steps`` being the :class:`NewtonStep` records since the previous one.
        """
        x = np.zeros(self.basis.N) if x is None else x
        smallest = max_step_ratio * 0.5**max_cuts
        reached, increment, failures = 0.0, max_step_ratio, 0
        for target in overlap_ratios:
            steps = []
            while reached < target:
                h = target if target - (reached + increment) < 1e-9 * max_step_ratio else reached + increment
                increment = h - reached
                try:
                    x_new, f, record = self.step(x, 0.5 * h * self.case.Rp, **newton)
                except NewtonError as exc:
                    failures += 1
                    increment *= 0.5
                    if increment < smallest or failures > 4 * max_cuts:
                        J, r, z, where = self.most_compressed(x)
                        raise LimitPointError(
                            f"the equilibrium path ends near h/Rp = {reached:.5g} for "
                            f"{replace(self.case, overlap_ratio=h).label()}, {self.where()}: "
                            f"Newton fails for every load step tried beyond it "
                            f"(down to {2 * increment:.2g} Rp, {failures} failures). Most compressed point: "
                            f"J = {J:.3g} in the {where} at (r, z)/Rp = ({r:.4f}, {z:.4f}). Last failure: {exc}",
                            reached,
                        ) from None
                    continue
                record.cuts, failures = failures, 0
                steps.append(record)
                x, reached, increment = x_new, h, min(max_step_ratio, 2.0 * increment)
            yield target, x, f, steps


# ---------------------------------------------------------------------------
# public API

def check_path(overlap_ratios) -> np.ndarray:
    h = np.asarray([check("overlap_ratio", float(v)) for v in np.atleast_1d(overlap_ratios)])
    if np.any(np.diff(h) <= 0):
        raise ParameterError(f"overlap_ratios must increase along the loading path, got {h.tolist()}")
    return h


def _check_step(max_step_ratio: float) -> float:
    if not (isinstance(max_step_ratio, (int, float)) and 0.0 < max_step_ratio <= 0.2):
        raise ParameterError(f"max_step_ratio must be in (0, 0.2], got {max_step_ratio!r}")
    return float(max_step_ratio)


@dataclass
class ForceDisplacement:
    """Force against overlap along one loading path, on one mesh: nonlinear and linear.

    With ``on_limit="stop"`` a path that ends at a limit point holds NaN
    beyond it; ``path_end`` is then the last overlap reached and
    ``limit_message`` says why (both empty/NaN-free when the whole path was solved).
    """

    overlap_ratio: np.ndarray  # h/Rp
    force_nonlinear: np.ndarray  # N
    force_linear: np.ndarray  # N, the small-strain model on the same mesh
    midplane_force_nonlinear: np.ndarray  # N, from the mid-plane's reactions (equal at equilibrium)
    iterations: np.ndarray  # Newton iterations spent reaching each overlap (failed attempts included)
    load_steps: np.ndarray  # load steps taken to reach each overlap
    mesh_scale: float
    ndofs: int
    path_end: float  # largest h/Rp reached
    limit_message: str = ""
    steps: list[NewtonStep] = field(default_factory=list)
    timings: dict = field(default_factory=dict)
    law: str = "neo_hookean"
    fillet_ratio: float = 0.0
    probed: dict = field(default_factory=dict)  # probe(model, x, kind) at probe_at: {"linear": ..., "nonlinear": ...}


def force_displacement(case: BondedPair, overlap_ratios, mesh_scale: float = 1.0, loaded_section: str = "free",
                       max_step_ratio: float = MAX_STEP_RATIO, element_order: int = 2,
                       sizes: MeshSizes = MeshSizes(), on_limit: str = "raise", law: str = "neo_hookean",
                       fillet_ratio: float = 0.0, probe_at: float | None = None, probe=None,
                       **newton) -> ForceDisplacement:
    """The force at each overlap of ``overlap_ratios`` (h/Rp, increasing) along one Newton continuation.

    ``case.overlap_ratio`` is ignored: the path sets the overlaps.  The linear
    force is the small-strain model on the same mesh (its force is linear in h).
    ``law`` is one of :data:`LAWS`; ``fillet_ratio`` rounds the bond's edge
    (:func:`bondcontact.fem.mesh2d.fillet_points`; 0: the paper's sharp edge).
    If the path ends at a limit point (:class:`LimitPointError`) it is raised,
    or with ``on_limit="stop"`` recorded in the result (NaN beyond it).
    ``probe(model, x, kind)``, if given, is called with the linear and the
    finite-strain solution at the overlap ``probe_at`` (one of
    ``overlap_ratios``); its results are in ``probed``.
    """
    if on_limit not in ("raise", "stop"):
        raise ParameterError(f"on_limit must be 'raise' or 'stop', got {on_limit!r}")
    h = check_path(overlap_ratios)
    max_step_ratio = _check_step(max_step_ratio)
    if probe is not None and not np.any(np.isclose(h, probe_at, rtol=0.0, atol=1e-12)):
        raise ParameterError(f"probe_at = {probe_at!r} must be one of the overlaps {h.tolist()}")
    start = time.perf_counter()
    model = HalfModel(case, mesh_scale, element_order, loaded_section, sizes, law, fillet_ratio)
    x_unit, unit = model.linear(0.5 * case.Rp)  # force at h = Rp: the linear force is unit * h/Rp
    probed = {"linear": probe(model, x_unit * probe_at, "linear")} if probe is not None else {}
    n = len(h)
    Fn, Fmid, its, nsteps = np.full(n, np.nan), np.full(n, np.nan), np.zeros(n, int), np.zeros(n, int)
    steps, path_end, message = [], 0.0, ""
    try:
        for i, (target, x, f, new) in enumerate(model.ramp(h, max_step_ratio, **newton)):
            Fn[i], Fmid[i] = model.force(f), model.midplane_force(f)
            its[i], nsteps[i] = sum(s.iterations for s in new), len(new)
            steps += new
            path_end = target
            if probe is not None and abs(target - probe_at) <= 1e-12:
                probed["nonlinear"] = probe(model, x, "nonlinear")
    except LimitPointError as exc:
        if on_limit == "raise":
            raise
        path_end, message = exc.overlap_ratio, str(exc)
    return ForceDisplacement(
        overlap_ratio=h, force_nonlinear=Fn, force_linear=unit * h, midplane_force_nonlinear=Fmid,
        iterations=its, load_steps=nsteps, mesh_scale=float(mesh_scale), ndofs=model.ndofs,
        path_end=float(path_end), limit_message=message, steps=steps,
        timings={"mesh_s": model.am.meshing_time_s, "setup_s": model.t_setup, "assemble_s": model.t_assemble,
                 "solve_s": model.t_solve, "total_s": time.perf_counter() - start},
        law=model.law, fillet_ratio=model.fillet_ratio, probed=probed,
    )


def solve(case: BondedPair, rtol: float = 1e-3, loaded_section: str = "free", mesh_scale: float | None = None,
          load_steps: int | None = None, element_order: int = 2, ratio: float = 0.5, max_levels: int = 7,
          sizes: MeshSizes = MeshSizes(), max_dofs: int = 500_000, allow_unconverged: bool = False,
          law: str = "neo_hookean", fillet_ratio: float = 0.0, **newton) -> FEResult:
    """Finite-strain force at ``case.overlap_ratio``, refined by :func:`~bondcontact.fem.refinement.refine`.

    The overlap is reached in ``load_steps`` equal Newton steps (default: one
    per :data:`MAX_STEP_RATIO` of h/Rp; a step is cut if Newton fails).  The
    acceptance rule, estimate and budget are those of every model; the
    reported force is the finest level's.  A level whose path ends at a limit
    point before the overlap raises :class:`LimitPointError`, quoting the
    coarser levels' forces; refinement that stops before the force meets
    ``rtol`` raises :class:`~bondcontact.fem.result.ConvergenceError`.
    """
    rtol = check("rtol", rtol)
    check_choice("loaded_section", loaded_section, LOADED_SECTIONS)
    if load_steps is None:
        load_steps = max(1, math.ceil(case.overlap_ratio / MAX_STEP_RATIO - 1e-9))
    if isinstance(load_steps, bool) or not isinstance(load_steps, int) or load_steps < 1:
        raise ParameterError(f"load_steps must be a positive integer, got {load_steps!r}")
    started = time.perf_counter(), time.process_time()
    start = (1.0 if rtol >= 1e-3 else 0.5) if mesh_scale is None else float(mesh_scale)
    done: list[Level] = []

    def level_at(s: float) -> Level:
        try:
            curve = force_displacement(case, [case.overlap_ratio], s, loaded_section,
                                       case.overlap_ratio / load_steps, element_order, sizes, law=law,
                                       fillet_ratio=fillet_ratio, **newton)
        except LimitPointError as exc:
            solved = "; ".join(f"mesh_scale {lv.mesh_scale:g}: {lv.value:.6g} N" for lv in done) or "none"
            raise LimitPointError(f"{exc}. Levels solved before it: {solved}", exc.overlap_ratio) from None
        level = Level(
            mesh_scale=s, element_order=element_order, ndofs=curve.ndofs, value=float(curve.force_nonlinear[0]),
            check_value=float(curve.midplane_force_nonlinear[0]), t_mesh_s=curve.timings["mesh_s"],
            t_assemble_s=curve.timings["assemble_s"], t_solve_s=curve.timings["solve_s"],
            info={"linear_force_N": float(curve.force_linear[0]), "load_steps": int(curve.load_steps[0]),
                  "newton_iterations": [step.iterations for step in curve.steps]},
        )
        done.append(level)
        return level

    ref = refine(level_at, start, ratio, rtol, Budget(max_levels, max_dofs))
    return conclude(ref, model="axisymmetric", case=case, label=f"{case.label()} (finite strain)",
                    loaded_section=loaded_section, kinematics="nonlinear", started=started,
                    allow_unconverged=allow_unconverged)
