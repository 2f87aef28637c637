"""Linear algebra of the models: constrained solves (direct or AMG-CG) on the sparsity patterns of
:mod:`bondcontact.fem.sparsity` (:class:`Pattern`, :class:`Parts`, re-exported here).

Nothing here knows the geometry.  :class:`Constrained` solves
``K x = 0`` on the free dofs of a pattern with the prescribed ones given (the
reduction to the free dofs is an index array made once per pattern and set of
prescribed dofs), by a sparse Cholesky factorisation whose symbolic part is reused (:data:`FACTORISATION`:
CHOLMOD's supernodal one where cvxopt is installed, QDLDL's otherwise).  :func:`solve_constrained_many`
is the 3D model's: up to :data:`DIRECT_MAX_DOFS` free dofs by one :class:`Constrained` factorisation for every
prescribed motion, and otherwise by conjugate gradients preconditioned with smoothed-aggregation AMG whose
near-nullspace is the six rigid-body modes (:func:`rigid_body_modes`), one solve per motion; it checks the
residual.
:func:`peak_rss_mb` reads the process's memory high-water mark; :func:`single_threaded_blas` is
:mod:`bondcontact.fem.blas`'s.
"""

from __future__ import annotations

import math
import resource

import numpy as np
import scipy.sparse as sp

from .blas import single_threaded_blas
from .sparsity import Parts, Pattern

__all__ = ["Pattern", "Parts", "Constrained", "FACTORISATION", "DIRECT_MAX_DOFS", "SolverError", "rigid_body_modes",
           "solve_constrained", "solve_constrained_many", "single_threaded_blas", "peak_rss_mb"]

#: 3D systems with fewer free unknowns than this are solved by a sparse Cholesky factorisation
#: (:class:`Constrained`), larger ones by AMG-preconditioned CG. Measured on the one-eighth P2 model's shear
#: (two motions, both solvers in one process: benchmarks/bench_solid3d.py --solvers, 2026-12-17, quiet
#: machine): the factorisation (CHOLMOD) took 1/5.7, 1/4.9 and 1/1.4 of CG's CPU time at 7.1k, 29k and 104k
#: dofs, the last with a 2.2 GB peak; the limit keeps the factor's memory at about that.
DIRECT_MAX_DOFS = 110_000


def _factorisation() -> str:
    """``BONDCONTACT_FACTORISATION`` if set (``cholmod`` or ``qdldl``), else ``cholmod`` where cvxopt is installed."""
    import importlib.util
    import os

    asked = os.environ.get("BONDCONTACT_FACTORISATION", "").strip().lower()
    if asked and asked not in ("cholmod", "qdldl"):
        raise ValueError(f"BONDCONTACT_FACTORISATION={asked!r}: allowed 'cholmod' or 'qdldl'")
    if asked == "cholmod" and importlib.util.find_spec("cvxopt") is None:
        raise ValueError("BONDCONTACT_FACTORISATION=cholmod needs cvxopt (pip install 'bondcontact[fast]')")
    return asked or ("cholmod" if importlib.util.find_spec("cvxopt") is not None else "qdldl")


#: The sparse Cholesky of :class:`Constrained`: ``"cholmod"``, CHOLMOD's supernodal L L^T (SuiteSparse, through
#: cvxopt: the optional extra ``fast``; GPL-3), or ``"qdldl"``, QDLDL's up-looking L D L^T (Apache-2.0), which
#: every install has.  Both are direct and agree to round-off; CHOLMOD's refactorisation was 3.4-7.7 times
#: faster on bending levels of 46k-712k unknowns (0.105 against 0.357 s, 0.66 against 4.34 s, 7.1 against
#: 54 s; benchmarks/bench_factorisation.py).
FACTORISATION = _factorisation()
#: ...on free blocks with at least this many nonzeros in their upper triangle (the count, not the unknowns: a
#: mode-1 level has 1.5 times a normal level's per row); smaller ones take QDLDL, as fast there.  Since CHOLMOD
#: refactorises in place (5944fe0) it is the faster from about 10k (bench_factorisation.py, one BLAS thread:
#: its refactorisation x1.4 at 16.5k, x2.2 at 59k; first factorisation x1.0-1.3; docs/finite-elements.md).
CHOLMOD_MIN_NONZEROS = 10_000
#: With QDLDL, :meth:`Constrained.solve_many` reuses the last factorisation as a CG preconditioner for a matrix
#: whose spectral spread against it is at most this (neighbouring Ep/Eb of the atlas grid: 3.16, 8-19 CG steps
#: measured; at 10, 11 steps at 99k unknowns took 1.35 s against 1.56 s for a refactorisation)...
PCG_MAX_SPREAD = 4.0
#: ...and which has at least this many unknowns per right-hand side (each right-hand side is one CG run,
#: a refactorisation serves them all): at 99k unknowns one right-hand side (bending) took 1.1 s by CG against
#: 2.0 s refactorised, at 42k two (shear, 15-19 steps each) made a shear sweep at Lc/Rp 0.001 slower (0.97 ->
#: 1.35 CPU-s per case with PCG_MIN_DOFS 40k); a refactorisation is 17 times a CG step at 99k, 58 times at 194k...
PCG_MIN_DOFS = 80_000
#: ...or, with CHOLMOD, this many: its refactorisation costs about 14 of its solves (0.66 s against 0.049 s at
#: 179k unknowns, bench_factorisation.py), no more than CG's 8-19 steps (each a solve and a product), so CG is
#: kept off the levels the models reach (an estimate from those timings; CG on CHOLMOD's factors was not timed)
PCG_MIN_DOFS_CHOLMOD = 1_000_000
#: ...to this relative residual on the free dofs, about a direct solve's own (1e-14 measured at 99k-194k
#: unknowns): the section forces then agree with a refactorisation's within 6e-12 relative at Rb/Rp 0.27
#: (180k unknowns) and 8.4e-10 at Rb/Rp 0.045, Ep/Eb 0.0316 (99k; there QDLDL and CHOLMOD, two direct
#: solvers, differ by 1.5e-9 on the same force).  A stop at 1e-12 left 1e-10 at 0.27: a reaction is
#: linear in the solution's error.
PCG_RTOL = 1e-14


class SolverError(RuntimeError):
    """The linear solver's result does not satisfy the equations to the tolerance asked for."""


class Constrained:
    """``K x = 0`` on the free dofs of a symmetric positive definite matrix of ``pattern``, ``x[prescribed]`` given.

    The free block's upper triangle is an index array into ``K``'s data, made
    once per pattern and set of prescribed dofs.  It is factorised
    by CHOLMOD (Chen, Davis, Hager, Rajamanickam; supernodal L L^T) or QDLDL
    (Stellato, Goulart, Banjac; L D L^T without pivoting, which a positive
    definite matrix does not need), as :data:`FACTORISATION` says: the first
    solve computes the fill-reducing (AMD) ordering and the elimination tree,
    later solves on the same pattern (other moduli on one mesh) refactorise the
    numbers only, and give bit for bit what a first solve would -- or, given a
    bound on their spectral spread against the last factorised matrix
    (:meth:`solve_many`), are solved by CG preconditioned with its factors,
    which agrees with a factorisation to round-off.  Raises
    :class:`SolverError` if the relative residual on the free dofs exceeds ``tol``.
    """

    def __init__(self, pattern: Pattern, prescribed: np.ndarray, tol: float = 1e-9):
        n = pattern.n
        free = np.ones(n, dtype=bool)
        free[prescribed] = False
        self.pattern, self.free, self.tol = pattern, free, tol
        row = np.repeat(np.arange(n), np.diff(pattern.indptr))
        # rows of the lower triangle in CSR are the columns of the upper triangle in CSC
        keep = free[row] & free[pattern.indices] & (pattern.indices <= row)
        new_index = np.cumsum(free) - 1
        self.size = int(free.sum())
        self.keep = np.flatnonzero(keep).astype(np.int32)
        self.indices = new_index[pattern.indices[keep]].astype(np.int32)
        counts = np.bincount(new_index[row[keep]], minlength=self.size)
        self.indptr = np.concatenate([[0], np.cumsum(counts)]).astype(np.int32)
        self.factorisation = ("cholmod" if FACTORISATION == "cholmod" and self.keep.size >= CHOLMOD_MIN_NONZEROS
                              else "qdldl")
        self._factor = None
        self._upper = None  # CHOLMOD: the free block's upper triangle (a cvxopt spmatrix, numbers replaced)
        self._block = None  # the free block's sparsity for CG, and its entries' positions in K's data
        self.last = ""
        self.iterations: list[int] = []  # CG steps of each preconditioned solve

    def solve(self, data: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(x, K x)``: ``x`` given on the prescribed dofs, ``K x = 0`` on the free ones (``data``: ``K``'s)."""
        return self.solve_many(data, [x])[0]

    def solve_many(self, data: np.ndarray, xs, spread: float | None = None) -> list[tuple[np.ndarray, np.ndarray]]:
        """:meth:`solve` for each of ``xs`` (prescribed values on the same dofs), factorising ``K`` once.

        ``spread``: a bound on the ratio of the largest to the smallest eigenvalue of ``F^-1 K``, ``F`` the
        matrix factorised last (for ``K = sum_m E_m K_m`` with positive semi-definite ``K_m`` and ``F`` the same
        sum at moduli ``E'_m``, the largest over the smallest of ``E_m / E'_m``).  If it is given, at most
        :data:`PCG_MAX_SPREAD` and the system has at least :data:`PCG_MIN_DOFS` unknowns per right-hand side,
        ``K`` is not factorised: each solve is conjugate gradients preconditioned by ``F``'s factors (at most
        22 steps at a spread of 3.16 by CG's bound, 8-19 measured, each a pair of triangular solves, against a
        refactorisation 58 times dearer than one at 194k unknowns), to a relative residual :data:`PCG_RTOL`,
        so the answer is that of a factorisation to round-off.  If CG does not get there, ``K`` is factorised
        after all (``self.last`` says which way each call went).
        """
        K = self.pattern.matrix(data)
        xs = list(xs)
        min_dofs = PCG_MIN_DOFS_CHOLMOD if self.factorisation == "cholmod" else PCG_MIN_DOFS
        if (spread is not None and self._factor is not None and spread <= PCG_MAX_SPREAD
                and self.size >= min_dofs * len(xs)):
            self.last = "cg"
            solved = [self._solve_preconditioned(K, x, spread) for x in xs]
            if all(s is not None for s in solved):
                return solved
        self.factorise(data)
        self.last = "factorised"
        return [self._solve_factored(K, x) for x in xs]

    def factorise(self, data: np.ndarray) -> None:
        """Cholesky factors of the free block of ``data`` (the symbolic part made at the first call, reused after)."""
        if self.factorisation == "cholmod":
            self._factorise_cholmod(data[self.keep])
            return
        import qdldl

        upper = sp.csc_matrix((data[self.keep], self.indices, self.indptr), shape=(self.size, self.size))
        if self._factor is None:
            self._factor = qdldl.Solver(upper, upper=True)
        else:
            self._factor.update(upper, upper=True)

    def _factorise_cholmod(self, values: np.ndarray) -> None:
        from cvxopt import cholmod, matrix, spmatrix

        if self._upper is None:
            # the free block's upper triangle in CSC, built once from triplets (its entries' order checked, as
            # cvxopt stores them), its numbers replaced in place at each refactorisation: building it again
            # from triplets cost half a numeric factorisation (0.096 against 0.178 s at 65k unknowns)
            columns = np.repeat(np.arange(self.size, dtype=np.int64), np.diff(self.indptr))
            A = spmatrix(matrix(np.arange(1.0, values.size + 1.0)), matrix(self.indices.astype(np.int64)),
                         matrix(columns), (self.size, self.size))
            if not np.array_equal(np.asarray(A.V).ravel(), np.arange(1.0, values.size + 1.0)):
                raise SolverError("CHOLMOD: cvxopt reordered the free block's entries")
            self._upper = A
        A = self._upper
        A.V = matrix(values)
        cholmod.options["supernodal"] = 2  # CHOLMOD chooses (supernodal on the levels that matter)
        if self._factor is None:
            self._factor = cholmod.symbolic(A, uplo="U")
        try:
            cholmod.numeric(A, self._factor)
        except ArithmeticError as exc:
            raise SolverError(f"CHOLMOD: the free block is not positive definite ({exc})") from exc

    def backsolve(self, b: np.ndarray) -> np.ndarray:
        """``A^-1 b`` by the last factors (``A`` the free block)."""
        if self.factorisation == "qdldl":
            return self._factor.solve(b)
        from cvxopt import cholmod, matrix

        B = matrix(b)
        cholmod.solve(self._factor, B)
        return np.array(B).ravel()

    def _rhs(self, K, x: np.ndarray) -> np.ndarray:
        return -(K @ np.where(self.free, 0.0, x))[self.free]

    def _solve_preconditioned(self, K, x: np.ndarray, spread: float) -> tuple[np.ndarray, np.ndarray] | None:
        """CG on the free block preconditioned by the last factors; None if it misses PCG_RTOL in its iterations."""
        b = self._rhs(K, x)
        nb = np.linalg.norm(b)
        if nb == 0.0:
            return self._finish(K, x, np.zeros_like(b), b)
        A = self._free_block(K)
        # CG's error after k steps is at most 2 ((sqrt(c) - 1) / (sqrt(c) + 1))**k (c the condition number,
        # here at most spread): twice that many steps before giving up
        rate = (math.sqrt(spread) - 1.0) / (math.sqrt(spread) + 1.0)
        maxiter = 10 if rate == 0.0 else 2 * int(math.ceil(math.log(PCG_RTOL / 2.0) / math.log(rate))) + 10
        xf = self.backsolve(b)
        r = b - A @ xf
        z = self.backsolve(r)
        p = z.copy()
        rz = float(r @ z)
        for k in range(maxiter):
            if np.linalg.norm(r) <= PCG_RTOL * nb:
                self.iterations.append(k)
                return self._finish(K, x, xf, b)
            Ap = A @ p
            alpha = rz / float(p @ Ap)
            xf += alpha * p
            r -= alpha * Ap
            z = self.backsolve(r)
            rz, rz_old = float(r @ z), rz
            p = z + (rz / rz_old) * p
        self.iterations.append(maxiter)
        return self._finish(K, x, xf, b) if np.linalg.norm(r) <= PCG_RTOL * nb else None

    def _free_block(self, K) -> sp.csr_matrix:
        """The free block of ``K`` (CSR); the positions of its entries in ``K.data`` are found once."""
        if self._block is None:
            # each entry's value is its position (+1, so that none is an explicit zero that indexing might drop)
            marked = sp.csr_matrix((np.arange(1.0, K.nnz + 1.0), K.indices, K.indptr), shape=K.shape)
            block = marked[self.free][:, self.free].tocsr()
            block.sort_indices()
            self._block = (block.data.astype(np.int64) - 1, block.indices, block.indptr)
        positions, indices, indptr = self._block
        return sp.csr_matrix((K.data[positions], indices, indptr), shape=(self.size, self.size))

    def _solve_factored(self, K, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        b = self._rhs(K, x)
        return self._finish(K, x, self.backsolve(b), b)

    def _finish(self, K, x: np.ndarray, xf: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        out = np.array(x, dtype=float)
        out[self.free] = xf
        Kx = K @ out
        nb = np.linalg.norm(b)
        rel = float(np.linalg.norm(Kx[self.free]) / nb) if nb > 0 else float(np.linalg.norm(Kx[self.free]))
        if not rel <= self.tol:
            raise SolverError(f"relative residual {rel:.2e} > {self.tol:.0e} after the {self.factorisation} solve"
                              f"{' (CG preconditioned by it)' if self.last == 'cg' else ''}")
        return out, Kx


def rigid_body_modes(basis, length: float) -> np.ndarray:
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


def solve_constrained(K, x, D, basis, length, tol: float, direct_max_dofs: int) -> tuple[np.ndarray, dict]:
    """Solve ``K x = 0`` on the free dofs with ``x[D]`` prescribed; return ``x`` and solver info
    (:func:`solve_constrained_many` of one motion)."""
    return solve_constrained_many(K, [x], D, basis, length, tol, direct_max_dofs)[0]


def solve_constrained_many(K, xs, D, basis, length, tol: float, direct_max_dofs: int) -> list[tuple[np.ndarray, dict]]:
    """:func:`solve_constrained` for each of ``xs`` (values on the same prescribed dofs ``D``): ``[(x, info)]``.

    Below ``direct_max_dofs`` free dofs one Cholesky factorisation of the free block (:class:`Constrained`)
    serves every motion; above, each is solved by CG with smoothed-aggregation AMG.  Raises
    :class:`SolverError` unless ``||b - A x|| <= tol ||b||`` on the free dofs.
    """
    N = K.shape[0]
    free = np.ones(N, dtype=bool)
    free[D] = False
    if free.sum() < direct_max_dofs:
        constrained = Constrained(Pattern.from_matrix(K), np.flatnonzero(~free), tol)
        solved = [x for x, _ in constrained.solve_many(K.data, xs)]
        method = f"direct ({constrained.factorisation})"
        return [(x, _residual(K, x0, x, free, {"method": method, "iterations": 0}, tol)) for x0, x in zip(xs, solved)]
    return [_solve_amg(K, x, free, basis, length, tol) for x in xs]


def _residual(K, x0, x, free, info: dict, tol: float) -> dict:
    """``info`` with the relative residual on the free dofs of ``x`` (right-hand side from ``x0``'s prescribed
    values); raises :class:`SolverError` above ``tol``."""
    b = -(K @ np.where(free, 0.0, x0))[free]
    r = (K @ x)[free]
    nb = np.linalg.norm(b)
    rel = float(np.linalg.norm(r) / nb) if nb > 0 else float(np.linalg.norm(r))
    info["relative_residual"] = rel
    if not rel <= tol:
        raise SolverError(f"relative residual {rel:.2e} > {tol:.0e} after {info['method']}")
    return info


def _solve_amg(K, x, free, basis, length, tol: float) -> tuple[np.ndarray, dict]:
    import pyamg

    N = K.shape[0]
    b = -(K @ np.where(free, 0.0, x))
    b[~free] = 0.0
    # Keep the full size, so that aggregation sees 3x3 nodal blocks: the
    # prescribed dofs become scaled identity rows decoupled from the rest.
    P = sp.diags(free.astype(float))
    d = float(K.diagonal()[free].mean())
    A = (P @ K @ P + sp.diags(d * (~free).astype(float))).tocsr()
    if all(np.array_equal(ix, np.arange(c, N, 3)) for c, ix in enumerate(basis.split_indices())):
        A = A.tobsr(blocksize=(3, 3))
    B = rigid_body_modes(basis, length)
    B[~free] = 0.0
    # 'splu' on the coarsest level: the default dense 'pinv' is slow with
    # threaded BLAS on a busy machine.
    ml = pyamg.smoothed_aggregation_solver(
        A, B=B, symmetry="hermitian", strength="symmetric", max_coarse=500, coarse_solver="splu"
    )
    res: list = []
    xa = ml.solve(b, tol=0.5 * tol, maxiter=2000, accel="cg", residuals=res)
    out = x.copy()
    out[free] = xa[free]
    info = {"method": "CG + smoothed-aggregation AMG", "iterations": len(res) - 1, "levels": len(ml.levels)}
    return out, _residual(K, x, out, free, info, tol)


def peak_rss_mb() -> float:
    """This process's peak resident memory in MB.

    ``VmHWM`` from /proc, because Linux keeps ``ru_maxrss`` across fork and exec,
    so a child process would report its parent's peak; ``ru_maxrss`` where /proc is absent.
    """
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
