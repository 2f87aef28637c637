r"""Finite-strain axisymmetric model of the bonded-sphere half model (total Lagrangian, Newton).

The mesh, boundaries and boundary conditions are those of
:mod:`bondcontact.axisymmetric`: :math:`u_z = 0` on ``midplane``,
:math:`u_z = -u` on ``loaded`` (:math:`u_r` free or clamped), :math:`u_r = 0`
on ``axis``.  Kinematics are exact: with the displacement gradient
:math:`H` on the reference section :math:`(R, Z)`,

.. math::  F = \begin{pmatrix} 1 + \partial_R u_r & \partial_Z u_r & 0 \\
           \partial_R u_z & 1 + \partial_Z u_z & 0 \\ 0 & 0 & 1 + u_r/R \end{pmatrix},

and the residual :math:`\int 2\pi R\, P(F) : \delta F(v)\, dR\, dZ` is the
virtual work of the whole body of revolution (so reactions are whole-body
forces, as in the linear model), with its exact tangent
:math:`\int 2\pi R\, \delta F(v) : \mathbb{A} : \delta F(\Delta u)`.

Material law: compressible neo-Hookean,

.. math::  W = \tfrac{\mu}{2}(\operatorname{tr} F^T F - 3) - \mu \ln J
           + \tfrac{\lambda}{2} (\ln J)^2, \qquad
           P = \mu (F - F^{-T}) + \lambda \ln J\, F^{-T},

with the Lamé parameters of each material's (E, nu).  Its linearisation at
:math:`F = I` is Hooke's law with the same :math:`(\lambda, \mu)`, so at small
strain it *is* the linear model (and its tangent at :math:`u = 0` is the
linear stiffness matrix).  Chosen over St Venant-Kirchhoff because the
contact zone is in compression: SVK's stored energy stays finite as
:math:`J \to 0` and its uniaxial compressive force peaks and falls past a
stretch of :math:`1/\sqrt{3}`, so it loses ellipticity and Newton can jump to
inverted states; the :math:`-\ln J` terms make neo-Hookean energy blow up as
:math:`J \to 0^+`.  :math:`P` is evaluated from :math:`H = F - I` without
the cancellation of :math:`F - F^{-T}` at small strain (``log1p`` for
:math:`\ln J`), so tiny overlaps keep full precision.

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
model does not have).  See :func:`curve_dataset` and the README.
"""

from __future__ import annotations

import functools
import math
import time
from dataclasses import dataclass, field, replace

import numpy as np

from .axisymmetric import _check_jacobians, lame, richardson
from .case import BondedPair, ParameterError, check
from .fe import FEResult
from .geometry import MeshSizes, mesh_half_model

__all__ = ["NewtonError", "LimitPointError", "neo_hookean", "HalfModel", "NewtonStep", "ForceDisplacement", "solve",
           "force_displacement", "uniaxial_cylinder_force", "KINDS", "CURVE_VARIABLES", "curve_dataset", "nonlinearity_rows",
           "nonlinearity_markdown", "write_table"]

#: the nonzero components (i, j) of F, H, P and dF in axisymmetry, in this order.
COMPONENTS = ((0, 0), (0, 1), (1, 0), (1, 1), (2, 2))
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


class NewtonError(RuntimeError):
    """Newton-Raphson did not converge, or the deformation turned an element inside out."""


class LimitPointError(NewtonError):
    """The loading path cannot be continued: no load step beyond ``overlap_ratio`` converges."""

    def __init__(self, message: str, overlap_ratio: float):
        super().__init__(message)
        self.overlap_ratio = overlap_ratio


# ---------------------------------------------------------------------------
# kinematics and the material law at quadrature points (arrays (5, nel, nqp))

def displacement_gradient(w, r) -> np.ndarray:
    """The five nonzero components of H = F - I of a vector field ``w`` (DiscreteField) at radii ``r``."""
    g = w.grad
    return np.array([g[0][0], g[0][1], g[1][0], g[1][1], w[0] / r])  # a DiscreteField is its own value


def neo_hookean(H: np.ndarray, lam: float, mu: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """First Piola-Kirchhoff stress P (5, ...), tangent dP/dF (5, 5, ...) and J of the compressible neo-Hookean law.

    ``H`` holds the components :data:`COMPONENTS` of F - I.  Raises
    :class:`NewtonError` if J <= 0 anywhere.
    """
    h11, h12, h21, h22, h33 = H
    d2m1 = h11 + h22 + h11 * h22 - h12 * h21  # det of the (r, z) block, minus 1
    det2 = 1.0 + d2m1
    Jm1 = d2m1 + h33 + h33 * d2m1
    J = 1.0 + Jm1
    if not np.all(J > 0.0):
        raise NewtonError(f"deformation with J <= 0 (min J = {float(np.min(J)):.3g}): an element is turned inside out")
    lnJ = np.log1p(Jm1)
    # G = F^-T, and G - I without cancellation
    cross = h12 * h21 - h11 * h22
    Gm = np.array([(cross - h11) / det2, -h21 / det2, -h12 / det2, (cross - h22) / det2, -h33 / (1.0 + h33)])
    G = Gm.copy()
    G[[0, 3, 4]] += 1.0
    P = mu * (H - Gm) + lam * lnJ * G
    # A_ijkl = mu d_ik d_jl + lam G_ij G_kl + (mu - lam lnJ) G_il G_kj
    full = np.zeros((3, 3) + H.shape[1:])
    for a, (i, j) in enumerate(COMPONENTS):
        full[i, j] = G[a]
    A = lam * G[:, None] * G[None, :]
    c = mu - lam * lnJ
    for a, (i, j) in enumerate(COMPONENTS):
        A[a, a] += mu
        for b, (k, l) in enumerate(COMPONENTS):
            A[a, b] += c * full[i, l] * full[k, j]
    return P, A, J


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
                 loaded_section: str = "free", sizes: MeshSizes = MeshSizes()):
        from skfem import Basis, ElementTriP1, ElementTriP2, ElementVector

        if loaded_section not in ("free", "clamped"):
            raise ParameterError(f"loaded_section must be 'free' or 'clamped', got {loaded_section!r}")
        self.case = case
        self.loaded_section = loaded_section
        self.am = mesh_half_model(case, mesh_scale, element_order, sizes,
                                  grade_loaded_edge=(loaded_section == "clamped"))
        t0 = time.perf_counter()
        mesh = self.am.mesh
        element = ElementVector(ElementTriP2() if element_order == 2 else ElementTriP1())
        intorder = 2 * element_order + 1
        self.basis = Basis(mesh, element, intorder=intorder)
        self.materials = []
        for name, E, nu in (("sphere", case.Ep, case.poisson), ("bond", case.Eb, case.poisson_bond)):
            sub = Basis(mesh, element, intorder=intorder, elements=mesh.subdomains[name])
            _check_jacobians(sub, name)
            self.materials.append((name, sub, *lame(E, nu)))
        loaded = self.basis.get_dofs("loaded")
        self.loaded_z = loaded.all("u^2")
        self.mid_z = self.basis.get_dofs("midplane").all("u^2")
        fixed = [self.loaded_z, self.mid_z, self.basis.get_dofs("axis").all("u^1")]
        if loaded_section == "clamped":
            fixed.append(loaded.all("u^1"))
        self.D = np.unique(np.concatenate(fixed))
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
                P, A, _ = neo_hookean(H, lam, mu)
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
        return f"{case.label()}, loaded section {self.loaded_section}, mesh_scale={self.am.mesh_scale:g}"

    def most_compressed(self, x: np.ndarray) -> tuple[float, float, float, str]:
        """Smallest J over the quadrature points, where it is (r/Rp, z/Rp), and in which material."""
        worst = (math.inf, math.nan, math.nan, "")
        for name, sub, lam, mu in self.materials:
            X = sub.default_parameters()["x"]
            _, _, J = neo_hookean(displacement_gradient(sub.interpolate(x), X[0]), lam, mu)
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
                            f"{replace(self.case, overlap_ratio=h).label()}, loaded section {self.loaded_section}, "
                            f"mesh_scale={self.am.mesh_scale:g}: Newton fails for every load step tried beyond it "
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

def _check_path(overlap_ratios) -> np.ndarray:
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


def force_displacement(case: BondedPair, overlap_ratios, mesh_scale: float = 1.0, loaded_section: str = "free",
                       max_step_ratio: float = MAX_STEP_RATIO, element_order: int = 2,
                       sizes: MeshSizes = MeshSizes(), on_limit: str = "raise", **newton) -> ForceDisplacement:
    """The force at each overlap of ``overlap_ratios`` (h/Rp, increasing) along one Newton continuation.

    ``case.overlap_ratio`` is ignored: the path sets the overlaps.  The linear
    force is the small-strain model on the same mesh (its force is linear in h).
    If the path ends at a limit point (:class:`LimitPointError`) it is raised,
    or with ``on_limit="stop"`` recorded in the result (NaN beyond it).
    """
    if on_limit not in ("raise", "stop"):
        raise ParameterError(f"on_limit must be 'raise' or 'stop', got {on_limit!r}")
    h = _check_path(overlap_ratios)
    max_step_ratio = _check_step(max_step_ratio)
    start = time.perf_counter()
    model = HalfModel(case, mesh_scale, element_order, loaded_section, sizes)
    _, unit = model.linear(0.5 * case.Rp)  # force at h = Rp: the linear force is unit * h/Rp
    n = len(h)
    Fn, Fmid, its, nsteps = np.full(n, np.nan), np.full(n, np.nan), np.zeros(n, int), np.zeros(n, int)
    steps, path_end, message = [], 0.0, ""
    try:
        for i, (target, _, f, new) in enumerate(model.ramp(h, max_step_ratio, **newton)):
            Fn[i], Fmid[i] = model.force(f), model.midplane_force(f)
            its[i], nsteps[i] = sum(s.iterations for s in new), len(new)
            steps += new
            path_end = target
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
    )


def solve(case: BondedPair, rtol: float = 1e-3, loaded_section: str = "free", mesh_scale: float | None = None,
          load_steps: int | None = None, element_order: int = 2, ratio: float = 0.5, max_levels: int = 7,
          sizes: MeshSizes = MeshSizes(), **newton) -> FEResult:
    """Finite-strain force at ``case.overlap_ratio``, refining until its estimated relative error is below ``rtol``.

    The overlap is reached in ``load_steps`` equal Newton steps (default: one
    per :data:`MAX_STEP_RATIO` of h/Rp; a step is cut if Newton fails).
    Levels and the Richardson estimate are those of
    :func:`bondcontact.axisymmetric.solve`; the reported force is the finest
    level's.  A level whose path ends at a limit point before the overlap
    raises :class:`LimitPointError`, quoting the coarser levels' forces.
    """
    rtol = check("rtol", rtol)
    if load_steps is None:
        load_steps = max(1, math.ceil(case.overlap_ratio / MAX_STEP_RATIO - 1e-9))
    if isinstance(load_steps, bool) or not isinstance(load_steps, int) or load_steps < 1:
        raise ParameterError(f"load_steps must be a positive integer, got {load_steps!r}")
    start = time.perf_counter()
    s = (1.0 if rtol >= 1e-3 else 0.5) if mesh_scale is None else float(mesh_scale)
    levels: list[dict] = []
    extrapolated, order, err = math.nan, math.nan, math.inf
    while len(levels) < max_levels:
        try:
            curve = force_displacement(case, [case.overlap_ratio], s, loaded_section,
                                       case.overlap_ratio / load_steps, element_order, sizes, **newton)
        except LimitPointError as exc:
            done = "; ".join(f"mesh_scale {lv['mesh_scale']:g}: {lv['force_N']:.6g} N" for lv in levels) or "none"
            raise LimitPointError(f"{exc}. Levels solved before it: {done}", exc.overlap_ratio) from None
        levels.append({
            "mesh_scale": s, "element_order": element_order, "ndofs": curve.ndofs,
            "force_N": float(curve.force_nonlinear[0]), "midplane_force_N": float(curve.midplane_force_nonlinear[0]),
            "linear_force_N": float(curve.force_linear[0]), "load_steps": int(curve.load_steps[0]),
            "newton_iterations": [step.iterations for step in curve.steps],
            "t_mesh_s": curve.timings["mesh_s"], "t_assemble_s": curve.timings["assemble_s"],
            "t_solve_s": curve.timings["solve_s"],
        })
        s *= ratio
        if len(levels) >= 3:
            extrapolated, order, err = richardson([lv["force_N"] for lv in levels], ratio)
            if err <= rtol:
                break
    finest = levels[-1]
    F = finest["force_N"]
    return FEResult(
        model="axisymmetric", normal_force_N=F, normal_force_normalised=F / (case.Ep * case.Rp**2),
        stiffness_N_per_m=F / case.h, estimated_rel_error=err, ndofs=finest["ndofs"],
        wall_time_s=time.perf_counter() - start, extrapolated_force_N=extrapolated, observed_order=order,
        midplane_force_N=finest["midplane_force_N"], loaded_section=loaded_section, kinematics="nonlinear",
        element_order=element_order, mesh_scale=finest["mesh_scale"], converged=bool(err <= rtol),
        levels=levels,
        timings={k: sum(lv[f"t_{k}"] for lv in levels) for k in ("mesh_s", "assemble_s", "solve_s")},
        case=case.as_dict(),
    )


def uniaxial_cylinder_force(case: BondedPair, overlap_ratio: float) -> float:
    r"""Closed-form force (N) of the neo-Hookean half model when it is a cylinder in uniaxial stress.

    At Rb/Rp = 1 and one material (Ep = Eb, equal nu) the half model is the
    cylinder :math:`r \le R_p`, :math:`0 \le z \le z_c = R_p + L_c/2`, and
    with the loaded section free to slide the deformation is homogeneous:
    axial stretch :math:`\lambda_z = 1 - u/z_c`, lateral stretch
    :math:`\lambda_r` from :math:`P_{rr} = \mu(\lambda_r - 1/\lambda_r) +
    \lambda \ln J/\lambda_r = 0` with :math:`J = \lambda_r^2\lambda_z`, and
    force :math:`F = -\pi R_p^2 P_{zz}`,
    :math:`P_{zz} = \mu(\lambda_z - 1/\lambda_z) + \lambda \ln J/\lambda_z`
    (derived from :func:`neo_hookean`'s P; at nu = 0, :math:`\lambda_r = 1`
    and :math:`F = \pi R_p^2 \tfrac{E}{2}(1/\lambda_z - \lambda_z)` exactly).
    """
    from scipy.optimize import brentq

    if case.bond_radius_ratio != 1.0 or case.modulus_ratio != 1.0 or case.poisson != case.poisson_bond:
        raise ParameterError(f"the uniaxial closed form needs Rb/Rp = 1 and one material, got {case.label()}")
    lam, mu = lame(case.Ep, case.poisson)
    zc = case.Rp * (1.0 + 0.5 * case.gap_ratio)
    lz = 1.0 - 0.5 * check("overlap_ratio", overlap_ratio) * case.Rp / zc
    lr = 1.0 if lam == 0.0 else brentq(lambda x: mu * (x - 1.0 / x) + lam * math.log(x * x * lz) / x,
                                       1.0, 1.0 / lz, xtol=1e-15, rtol=4 * np.finfo(float).eps)
    Pzz = mu * (lz - 1.0 / lz) + lam * math.log(lr * lr * lz) / lz
    return -math.pi * case.Rp**2 * Pzz


# ---------------------------------------------------------------------------
# Fig. 9: the force-displacement dataset and the nonlinearity table

#: the two models of Fig. 9, as variables name them.
KINDS = {"linear": "geometrically linear FE", "nonlinear": "finite-strain FE (neo-Hookean)"}

#: name -> (long_name, units) of the variables of :func:`curve_dataset`.
CURVE_VARIABLES: dict[str, tuple[str, str]] = {
    **{f"normal_force_{k}_levels": (f"normal force Fn, {name}, per mesh", "N") for k, name in KINDS.items()},
    "relative_difference_levels": ("relative difference Fn_nonlinear/Fn_linear - 1 on the same mesh", "1"),
    "newton_iterations_levels": ("Newton iterations spent reaching this overlap from the previous one", "1"),
    "ndofs": ("degrees of freedom of the FE mesh", "1"),
    "path_end_overlap_ratio": ("largest h/Rp the finite-strain loading path reached on this mesh", "1"),
    "wall_time": ("wall time of the linear and finite-strain solves on this mesh, meshing included", "s"),
    "normal_force_linear": (f"normal force Fn, {KINDS['linear']} (finest mesh)", "N"),
    "normal_force_nonlinear": (f"normal force Fn, {KINDS['nonlinear']} (finest mesh that reached h)", "N"),
    "relative_difference": ("relative difference Fn_nonlinear/Fn_linear - 1 (finest mesh that reached h)", "1"),
    "mesh_scale_nonlinear": ("mesh scale of normal_force_nonlinear and relative_difference", "1"),
    **{f"estimated_rel_error_{k}": (f"estimated relative error of normal_force_{k} (Richardson, safety factor 3)",
                                    "1") for k in KINDS},
}


def _geometric(mesh_scales) -> tuple[np.ndarray, float]:
    s = np.asarray([check("mesh_scale", float(v)) for v in np.atleast_1d(mesh_scales)])
    ratio = float(s[1] / s[0]) if s.size > 1 else 0.5
    if not 0.0 < ratio < 1.0 or not np.allclose(s[1:] / s[:-1], ratio, rtol=1e-6, atol=0.0):
        raise ParameterError(f"mesh_scales must shrink by one constant ratio (for Richardson), got {s.tolist()}")
    return s, ratio


def _estimate(values: np.ndarray, ratio: float) -> float:
    """Richardson's relative error estimate of the last of ``values`` (NaN with fewer than three)."""
    return richardson(list(values), ratio)[2] if len(values) >= 3 else math.nan


def curve_dataset(case: BondedPair, overlap_ratios, mesh_scales, loaded_section: str = "free",
                  max_step_ratio: float = MAX_STEP_RATIO, log=None):
    """Fig. 9's data: force against h/Rp, linear and finite-strain, on each mesh of ``mesh_scales``.

    ``mesh_scales`` shrink by a constant ratio.  A finite-strain path that
    ends at a limit point (:class:`LimitPointError`) is kept up to there (NaN
    beyond; where and why in ``path_end_overlap_ratio`` and the attribute
    ``path_ends``).  The best estimates (no ``_levels`` suffix) are taken at
    each h from the finest mesh of the unbroken run of refinements, coarsest
    first, that reached h; their errors are Richardson estimates over that run.
    """
    import json

    import xarray as xr

    from .analytical import force_paper
    from .dataset import PAPER, PAPER_FORCE_COMMENT, QUANTITIES, parameter_attrs, set_cf_attrs

    h = _check_path(overlap_ratios)
    s, ratio = _geometric(mesh_scales)
    curves = []
    for scale in s:
        curve = force_displacement(case, h, float(scale), loaded_section, max_step_ratio, on_limit="stop")
        curves.append(curve)
        if log is not None:
            print(f"mesh_scale {scale:g}: {curve.ndofs} dofs, path end h/Rp = {curve.path_end:g}, "
                  f"{sum(st.iterations for st in curve.steps)} Newton iterations in {len(curve.steps)} steps, "
                  f"{curve.timings['total_s']:.1f} s {curve.limit_message}", file=log, flush=True)
    Fl = np.array([c.force_linear for c in curves])
    Fn = np.array([c.force_nonlinear for c in curves])
    reached = ~np.isnan(Fn)
    run = np.cumprod(reached, axis=0).astype(bool)  # reached on this mesh and on every coarser one
    best = run.sum(axis=0) - 1  # index of the finest mesh of the run (-1: not even the coarsest)
    cols = np.arange(h.size)
    pick = np.where(best >= 0, best, 0)
    Fn_best = np.where(best >= 0, Fn[pick, cols], np.nan)
    Fl_same = Fl[pick, cols]
    err_nl = [_estimate(Fn[: b + 1, j], ratio) if b >= 0 else math.nan for j, b in enumerate(best)]
    err_l = [_estimate(Fl[:, j], ratio) for j in cols]
    iterations = np.where(reached, np.array([c.iterations for c in curves]), np.nan)

    levels, path = ("mesh_scale", "overlap_ratio"), ("overlap_ratio",)
    data = {
        "normal_force_linear_levels": (levels, Fl),
        "normal_force_nonlinear_levels": (levels, Fn),
        "relative_difference_levels": (levels, Fn / Fl - 1.0),
        "newton_iterations_levels": (levels, iterations),
        "ndofs": ("mesh_scale", np.array([c.ndofs for c in curves])),
        "path_end_overlap_ratio": ("mesh_scale", np.array([c.path_end for c in curves])),
        "wall_time": ("mesh_scale", np.array([c.timings["total_s"] for c in curves])),
        "normal_force_linear": (path, Fl[-1]),
        "normal_force_nonlinear": (path, Fn_best),
        "relative_difference": (path, Fn_best / Fl_same - 1.0),
        "mesh_scale_nonlinear": (path, np.where(best >= 0, s[pick], np.nan)),
        "estimated_rel_error_linear": (path, np.array(err_l)),
        "estimated_rel_error_nonlinear": (path, np.array(err_nl)),
    }
    long_name, units = QUANTITIES["force_paper"]
    for kind, name in KINDS.items():
        data[f"force_paper_{kind}"] = (path, force_paper(data[f"normal_force_{kind}"][1], case.Ep, case.Rp),
                                       {"long_name": f"{long_name}, {name}", "units": units, "quantity": long_name,
                                        "model": name, "comment": PAPER_FORCE_COMMENT})
    scalars = {name: getattr(case, name) for name in ("bond_radius_ratio", "modulus_ratio", "gap_ratio", "poisson",
                                                       "poisson_bond", "particle_radius", "particle_modulus")}
    ds = xr.Dataset(
        data,
        coords={"overlap_ratio": h, "mesh_scale": s, **scalars},
        attrs={
            "title": "Force against overlap of two bonded spheres: geometrically linear and finite-strain FE (Fig. 9)",
            "references": PAPER,
            "comment": (
                "Axisymmetric half model (bondcontact.geometry), P2 elements, whole-body forces. Finite strain: "
                "total Lagrangian, compressible neo-Hookean with each material's Lame parameters, Newton-Raphson "
                "with load stepping (bondcontact.nonlinear). The linear force is the small-strain model on the "
                "same mesh. relative_difference compares both on the same mesh."
            ),
            "loaded_section": loaded_section,
            "max_step_ratio": max_step_ratio,
            "newton_tol_residual": TOL_RESIDUAL,
            "newton_tol_energy": TOL_ENERGY,
            "path_ends": json.dumps({f"{c.mesh_scale:g}": c.limit_message or "the whole path was solved"
                                     for c in curves}),
            "Conventions": "CF-1.10",
        },
    )
    set_cf_attrs(ds, {k: v for k, v in CURVE_VARIABLES.items() if k in ds})
    set_cf_attrs(ds, parameter_attrs("overlap_ratio", *scalars))
    set_cf_attrs(ds, {"mesh_scale": ("mesh scale: element sizes relative to the default mesh (smaller is finer)",
                                     "1")})
    return ds


def _first_above(h: np.ndarray, rd: np.ndarray, threshold: float) -> float:
    """First h where |rd| exceeds ``threshold``, interpolated linearly from the origin's rd = 0; NaN if never."""
    hh, dd = np.concatenate([[0.0], h]), np.abs(np.concatenate([[0.0], rd]))
    above = np.flatnonzero(dd > threshold)
    if above.size == 0:
        return math.nan
    j = above[0]
    return float(hh[j - 1] + (threshold - dd[j - 1]) * (hh[j] - hh[j - 1]) / (dd[j] - dd[j - 1]))


def nonlinearity_rows(ds, at: float = 0.04, thresholds=(0.01, 0.05)) -> list[dict]:
    """One row per mesh: the relative difference at ``at`` and at the path's end, and where |rd| first exceeds each threshold."""
    h = ds["overlap_ratio"].values
    if not np.any(np.isclose(h, at, rtol=0.0, atol=1e-12)):
        raise ParameterError(f"table_overlap_ratio = {at:g} must be one of the solved overlaps {h.tolist()}")
    rows = []
    for s in ds["mesh_scale"].values:
        level = ds.sel(mesh_scale=s)
        rd = level["relative_difference_levels"].values
        solved = ~np.isnan(rd)
        row = {"mesh_scale": float(s), "ndofs": int(level["ndofs"]),
               "path_end_overlap_ratio": float(level["path_end_overlap_ratio"]),
               f"relative_difference_pct_at_{at:g}": 100.0 * float(level["relative_difference_levels"].sel(
                   overlap_ratio=at, method="nearest")),
               f"relative_difference_pct_at_{h[-1]:g}": 100.0 * float(rd[-1])}
        for t in thresholds:
            row[f"overlap_ratio_abs_difference_above_{100 * t:g}pct"] = _first_above(h[solved], rd[solved], t)
        rows.append(row)
    return rows


def _cell(value) -> str:
    if isinstance(value, float):
        return "–" if math.isnan(value) else f"{value:.4g}"
    return str(value)


def nonlinearity_markdown(ds, rows: list[dict], at: float = 0.04) -> str:
    """The table as Markdown, with the finding at ``at`` stated from the numbers."""
    key = f"relative_difference_pct_at_{at:g}"
    values = np.array([r[key] for r in rows])
    finest = rows[-1]
    softer = "softer" if finest[key] < 0 else "stiffer"
    lines = [
        f"# Geometric nonlinearity (Fig. 9): Rb/Rp = {float(ds.bond_radius_ratio):g}, "
        f"Ep/Eb = {float(ds.modulus_ratio):g}, Lc/Rp = {float(ds.gap_ratio):g}",
        "",
        "Relative difference = Fn(finite strain, neo-Hookean) / Fn(linear) − 1, both on the same mesh, in %. "
        "'–' in a relative-difference column: that mesh's loading path ended (at a limit point, "
        "`path_end_overlap_ratio`) before this overlap; in a threshold column: |difference| stays below the "
        "threshold up to the path's end.",
        "",
        f"At h/Rp = {at:g} the difference is between {np.nanmin(values):+.2f} % and {np.nanmax(values):+.2f} % "
        f"over the {len(rows)} meshes; on the finest (mesh_scale {finest['mesh_scale']:g}) the finite-strain "
        f"force is {abs(finest[key]):.2f} % {softer} than the linear one.",
        "",
        "| " + " | ".join(rows[0]) + " |",
        "|" + "|".join("---" for _ in rows[0]) + "|",
        *("| " + " | ".join(_cell(v) for v in row.values()) + " |" for row in rows),
    ]
    return "\n".join(lines) + "\n"


def write_table(ds, csv_path, md_path, at: float = 0.04, thresholds=(0.01, 0.05)) -> list[dict]:
    """Write :func:`nonlinearity_rows` as CSV and Markdown, each atomically; return the rows."""
    import pandas as pd

    from .dataset import write_text

    rows = nonlinearity_rows(ds, at, thresholds)
    write_text(pd.DataFrame(rows).to_csv(index=False, float_format="%.10g", lineterminator="\n"), csv_path)
    write_text(nonlinearity_markdown(ds, rows, at), md_path)
    return rows
