r"""A certified reduced basis for the cases of a sweep on one mesh level.

On one level, every case of a sweep has the stiffness :math:`K(\theta) = \sum_q \theta_q K_q` of the same
positive semi-definite Lame parts :math:`K_q` (:class:`bondcontact.fem.axisymmetric.Stiffness`), with the
coefficients :math:`\theta = (\lambda_m, \mu_m)_m` of its moduli and Poisson ratios; only the numbers change.
Solving each case by its own Cholesky factorisation is what a sweep's large levels spend their time on.
:class:`ReducedBasis` solves a case instead in the span :math:`V` of the free-dof solutions of the cases it
factorised (a Galerkin projection, ``dim V`` unknowns), and accepts the reduced solution only when a
rigorous bound on its error is below :data:`REDUCED_FRACTION` of the sweep's rtol; otherwise it factorises
that case, solves it exactly and adds its solutions to :math:`V` (a greedy choice of snapshots, in the order
the cases come: :func:`order`).

**The bound.** For each prescribed motion :math:`x` (the lift) let :math:`u = x + e_f` be the exact solution
and :math:`u_N = x + V a` the reduced one.  Galerkin orthogonality gives the energies' difference exactly,

.. math::  u_N^T K u_N - u^T K u = \|u_N - u\|_K^2 \ge 0 ,

so the reduced stiffness is an upper bound of the level's, and for two motions
:math:`|u_{N,i}^T K u_{N,j} - u_i^T K u_j| \le \|u_{N,i} - u_i\|_K \|u_{N,j} - u_j\|_K`: the section forces'
errors are quadratic in the solutions'.  With :math:`r` the reduced solution's residual on the free dofs and
:math:`F` the free block last factorised (at coefficients :math:`\bar\theta`),

.. math::  \|u_N - u\|_K^2 \le r^T F^{-1} r / \alpha , \qquad
           K(\theta) \succeq \alpha\, K(\bar\theta) .

The constant :math:`\alpha` follows from the parts' structure (:func:`coercivity_ratio`): per material
:math:`0 \preceq K_m^\lambda \preceq c\, K_m^\mu` with :math:`c` the largest eigenvalue of
:math:`D_\lambda` against :math:`D_\mu` (:func:`trace_constant`: 3/2 for the 3D strain, as
:math:`(\mathrm{tr}\,\varepsilon)^2 \le 3\,\varepsilon:\varepsilon`), so :math:`(\lambda - \alpha\bar\lambda) K^\lambda
+ (\mu - \alpha\bar\mu) K^\mu \succeq 0` for every
:math:`\alpha \le \min(\mu/\bar\mu, \max(\lambda/\bar\lambda, (\mu + c\lambda)/(\bar\mu + c\bar\lambda)))`.
Each case thus costs the reduced system, the products with its assembled matrix and one pair of triangular
solves per motion instead of a factorisation, and its values are the level's to within a relative
:data:`REDUCED_FRACTION` of the sweep's rtol of each stiffness (the certified energy gap; the mid-plane
check force, a linear functional, only to about its square root).

The reduced solution satisfies the free equations only up to ``r``; :class:`ReducedBasis` returns
``(x, K x)`` as :meth:`bondcontact.fem.linalg.Constrained.solve_many` does, and :attr:`ReducedBasis.last`
says whether the last call was ``"reduced"`` (with :attr:`ReducedBasis.last_bound`, the largest relative
bound of its motions) or ``"factorised"``.
"""

from __future__ import annotations

import os

import numpy as np

from .linalg import Constrained, Pattern

__all__ = ["ENABLED", "REDUCED_FRACTION", "REDUCED_KEYS", "REDUCED_MIN_NNZ", "ReducedBasis", "applies",
           "case_coefficients", "coercivity_ratio", "for_sweep", "order", "reduced_info", "sweep_order",
           "trace_constant"]

#: A reduced solution is accepted when the bound on each motion's energy error, relative to its stiffness,
#: is at most this fraction of the sweep's rtol (1e-5 at the atlas's 1e-3): two decades below the
#: differences between levels that the ladder's estimate is built from.  The bound is added to the
#: estimated error of every ladder whose last levels were reduced (bondcontact.fem.refinement).
REDUCED_FRACTION = 0.01
#: Levels whose stiffness has fewer nonzeros than this are factorised case by case: there a factorisation
#: (its cost grows with the nonzeros more than with the unknowns: a scalar torsion level has a third of a
#: vector level's per row) costs no more than the reduced solve's products and triangular solves.  Measured
#: on the atlas job Rb/Rp 0.27, Lc/Rp 0.0173, 81 cases: with the basis from 5k unknowns up, torsion went
#: 1.52 -> 1.92 CPU-s (its levels of 4k and 16k scalar unknowns have 48k and 178k nonzeros), while shear
#: and bending gained on their 13k-unknown levels (430-440k nonzeros); the normal load's 8.5k level (191k)
#: gained nothing.
REDUCED_MIN_NNZ = 300_000
#: The basis is restarted (dropped and rebuilt from the next cases) once it has this many vectors.
MAX_BASIS = 60


def _enabled() -> bool:
    asked = os.environ.get("BONDCONTACT_REDUCED_BASIS", "").strip().lower()
    if asked and asked not in ("on", "off"):
        raise ValueError(f"BONDCONTACT_REDUCED_BASIS={asked!r}: allowed 'on' or 'off'")
    return asked != "off"


#: Sweeps use :class:`ReducedBasis` on their large levels unless ``BONDCONTACT_REDUCED_BASIS=off``.
ENABLED = _enabled()


def for_sweep(constrained: Constrained, pattern: Pattern, parts: dict, lame_matrices, cases: int,
              rtol: float) -> ReducedBasis | None:
    """A :class:`ReducedBasis` for a sweep of ``cases`` cases to ``rtol`` on a level (its solver, pattern, Lame
    parts and their ``(D_lambda, D_mu)``), or None where case-by-case factorisation is as cheap: fewer than
    two cases, a pattern of fewer than :data:`REDUCED_MIN_NNZ` nonzeros, or ``BONDCONTACT_REDUCED_BASIS=off``."""
    if not applies(pattern, cases):
        return None
    return ReducedBasis(constrained, pattern, parts, trace_constant(*lame_matrices), REDUCED_FRACTION * rtol)


def applies(pattern: Pattern, cases: int) -> bool:
    """Whether a sweep of ``cases`` cases solves a level of ``pattern`` in a reduced basis (:func:`for_sweep`)."""
    return ENABLED and cases > 1 and pattern.nnz >= REDUCED_MIN_NNZ


def sweep_order(reduced: ReducedBasis | None, cases, active: list) -> list:
    """``active`` (indices into ``cases``) in the order a level's sweep solves them: :func:`order` of their
    :func:`case_coefficients` if the level has a reduced basis, as given otherwise."""
    if reduced is None:
        return active
    return [active[i] for i in order([case_coefficients(cases[k]) for k in active])]


def case_coefficients(case) -> dict:
    """The Lame constants of a :class:`~bondcontact.case.BondedPair`'s three materials, as :func:`order` takes them."""
    from skfem.models.elasticity import lame_parameters as lame

    out = {}
    for name, E, nu in (("i", case.Ei, case.poisson), ("j", case.Ej, case.partner_poisson),
                        ("bond", case.Eb, case.poisson_bond)):
        out[(name, "lambda")], out[(name, "mu")] = lame(E, nu)
    return out


def order(coefficients: list[dict], seeds: int = 4) -> list[int]:
    """An order in which to solve cases (their :func:`case_coefficients`) on a level with a :class:`ReducedBasis`:
    first ``seeds`` cases spread over the parameters (farthest-point, from the case nearest the middle), whose
    solutions span the rest, then the others each after its nearest (so that the factors the bound refers to
    are a neighbour's).  Distances are between the logarithms of the
    coefficients: what the bound's ratio of coefficients measures."""
    keys = sorted({k for c in coefficients for k, v in c.items() if v > 0.0})
    X = np.log(np.array([[max(c.get(k, 0.0), 1e-300) for k in keys] for c in coefficients]))
    n = len(X)
    if n <= 2:
        return list(range(n))
    first = int(np.argmin(np.linalg.norm(X - X.mean(axis=0), axis=1)))
    out, left = [first], set(range(n)) - {first}
    nearest = np.linalg.norm(X - X[first], axis=1)
    while left and len(out) < min(seeds, n):
        k = max(left, key=lambda i: nearest[i])
        out.append(k)
        left.discard(k)
        nearest = np.minimum(nearest, np.linalg.norm(X - X[k], axis=1))
    while left:
        k = min(left, key=lambda i: float(np.linalg.norm(X[i] - X[out[-1]])))
        out.append(k)
        left.discard(k)
    return out


def trace_constant(D_lambda: np.ndarray, D_mu: np.ndarray) -> float:
    """The least ``c`` with ``D_lambda <= c D_mu`` (both symmetric, ``D_mu`` positive definite): then every
    element's, and so every material's, ``K^lambda <= c K^mu`` (the quadrature weights are positive)."""
    L = np.linalg.cholesky(np.asarray(D_mu, dtype=float))
    Li = np.linalg.inv(L)
    return float(max(np.linalg.eigvalsh(Li @ np.asarray(D_lambda, dtype=float) @ Li.T).max(), 0.0))


def coercivity_ratio(new: dict, ref: dict, c: float) -> float:
    """The largest ``alpha`` with ``K(new) >= alpha K(ref)`` that the parts' structure proves: ``new`` and
    ``ref`` map ``(material, "lambda" | "mu")`` to coefficients (all >= 0, every ``mu`` > 0), ``c`` the
    :func:`trace_constant` (``K_m^lambda <= c K_m^mu``)."""
    alpha = np.inf
    for material in {m for m, _ in new}:
        lam, mu = new[(material, "lambda")], new[(material, "mu")]
        lam0, mu0 = ref[(material, "lambda")], ref[(material, "mu")]
        if not (mu > 0.0 and mu0 > 0.0 and lam >= 0.0 and lam0 >= 0.0):
            raise ValueError(f"coercivity_ratio: material {material!r} needs mu > 0 and lambda >= 0")
        a = mu / mu0 if lam0 == 0.0 else min(mu / mu0, max(lam / lam0, (mu + c * lam) / (mu0 + c * lam0)))
        alpha = min(alpha, a)
    return float(alpha)


class ReducedBasis:
    """Galerkin-reduced solves of one level's cases, certified case by case (module docstring).

    ``constrained`` is the level's solver (its factors are the bound's reference and are refactorised at each
    case that is solved exactly), ``pattern`` and ``parts`` the level's
    :class:`~bondcontact.fem.axisymmetric.Stiffness`, ``c`` the :func:`trace_constant` of its Lame matrices.
    """

    def __init__(self, constrained: Constrained, pattern: Pattern, parts: dict, c: float,
                 rtol: float):
        self.constrained, self.pattern, self.parts, self.c, self.rtol = constrained, pattern, parts, c, rtol
        self.V = np.zeros((constrained.size, 0))
        self.A = {key: np.zeros((0, 0)) for key in parts}  # V^T K_q V on the free dofs
        self.reference: dict | None = None  # the coefficients of the factors the constrained solver holds
        self.last, self.last_bound = "", np.nan
        self.counts = {"reduced": 0, "factorised": 0}

    def solve_many(self, coefficients: dict, xs) -> list[tuple[np.ndarray, np.ndarray]]:
        """``[(x, K x)]`` for each prescribed ``x`` of ``xs`` at ``coefficients`` (``(material, part) -> value``)."""
        data = self.parts.combine(coefficients)
        K = self.pattern.matrix(data)
        xs = [np.asarray(x, dtype=float) for x in xs]
        if self.V.shape[1] and self.reference is not None:
            solved = self._reduced(K, coefficients, xs)
            if solved is not None:
                self.counts["reduced"] += 1
                return solved
        solved = self.constrained.solve_many(data, xs)
        self.reference = dict(coefficients)
        self._extend([x[self.constrained.free] for x, _ in solved])
        self.last, self.last_bound = "factorised", 0.0
        self.counts["factorised"] += 1
        return solved

    def _reduced(self, K, coefficients: dict, xs) -> list | None:
        free = self.constrained.free
        A = sum(value * self.A[key] for key, value in coefficients.items() if value != 0.0)
        lifts = [np.where(free, 0.0, x) for x in xs]
        B = self.V.T @ np.column_stack([-(K @ x)[free] for x in lifts])
        try:
            a = np.linalg.solve(A, B)
        except np.linalg.LinAlgError:
            return None
        alpha = coercivity_ratio(coefficients, self.reference, self.c)
        out, worst = [], 0.0
        for j, x in enumerate(lifts):
            full = x.copy()
            full[free] = self.V @ a[:, j]
            Kx = K @ full
            r = Kx[free]  # minus the residual of the free equations
            energy = float(full @ Kx)
            bound = float(r @ self.constrained.backsolve(r)) / alpha
            if not (energy > 0.0 and bound <= self.rtol * energy):
                return None
            worst = max(worst, bound / energy)
            out.append((full, Kx))
        self.last, self.last_bound = "reduced", worst
        return out

    def _extend(self, vectors) -> None:
        """Add ``vectors`` (free-dof solutions) to the basis, orthonormalised (twice, classical Gram-Schmidt)."""
        if self.V.shape[1] + len(vectors) > MAX_BASIS:
            self.V = np.zeros((self.constrained.size, 0))
            self.A = {key: np.zeros((0, 0)) for key in self.parts}
        new = []
        for v in vectors:
            norm0 = np.linalg.norm(v)
            if norm0 == 0.0:
                continue
            for _ in range(2):
                for W in (self.V, *new):
                    W = W.reshape(len(v), -1)
                    v = v - W @ (W.T @ v)
            norm = np.linalg.norm(v)
            if norm > 1e-10 * norm0:
                new.append(v / norm)
        if not new:
            return
        W = np.column_stack(new)
        free = self.constrained.free
        padded = np.zeros((self.pattern.n, W.shape[1]))
        padded[free] = W
        for key, KW in self.parts.times(self.pattern, padded).items():
            KW = KW[free]
            old, cross = self.A[key], self.V.T @ KW
            top = np.hstack([old, cross])
            bottom = np.hstack([cross.T, W.T @ KW])
            A = np.vstack([top, bottom])
            self.A[key] = 0.5 * (A + A.T)
        self.V = np.hstack([self.V, W])


#: the keys :func:`reduced_info` gives
REDUCED_KEYS = ("solved_by", "reduced_bound", "basis")


def reduced_info(reduced: ReducedBasis | None) -> dict:
    """What a level's ``info`` records of its solve by ``reduced`` (nothing if the level was not reduced)."""
    if reduced is None:
        return {}
    return {"solved_by": reduced.last, "reduced_bound": float(reduced.last_bound), "basis": int(reduced.V.shape[1])}
