r"""Static condensation of a two-material level onto the dofs its materials share: a sweep's moduli on one level.

A level's stiffness is ``K = sum_m E_m M_m(nu_m)``: each material's matrix at unit modulus
(:class:`~bondcontact.fem.axisymmetric.Stiffness`'s Lame parts at ``E = 1``), scaled by its modulus.  A free
dof is in one material's interior (the dofs of its elements only) or on the interface ``I`` (dofs of both), and
the interiors of two materials never meet in an element.  Eliminating each material's interior,

.. math::  S_m = M_{II} - M_{Ii} M_{ii}^{-1} M_{iI}, \qquad
           \Big(\sum_m E_m S_m\Big) x_I = -\sum_m E_m G_m x_Q ,

leaves a dense system of the interface's size (about 200 unknowns where the level has 5k) whose matrices do not
depend on the moduli: ``S_m``, and ``G_m`` and ``H_m``, the couplings of the interface and of the prescribed
motions ``Q`` (the lift, and each reaction asked for) that the elimination leaves.  The summed reactions of
``Q`` are then ``sum_m E_m (G_m^T x_I + H_m x_Q)``, so a modulus of a sweep costs that dense solve instead of a
sparse factorisation of the level (what each modulus paid before: ten moduli on one geometry cost 1.6-1.8
times one case; issue 13 asked for 1.5).  Making the matrices costs about two of the level's direct solves, once
per pair of Poisson ratios: both materials' matrices factorised as one block-diagonal matrix by CHOLMOD with
the interface ordered last, so that the factor's last blocks are the Cholesky factors of the ``S_m``
(``S_m = L_22 L_22^T``), and the functionals' interior solves by those factors.  So only a sweep condenses,
on a level where it solves at least :data:`MIN_CASES` cases (the half model's
:func:`~bondcontact.fem.axisymmetric.solve_cases`); a single case keeps its direct solve.

The reactions are the direct solve's to round-off (tests/test_condensed.py: within 1e-9 relative, 2e-14 at
moderate moduli ratios); the interior solves' residuals and the dense one's are checked as
:class:`~bondcontact.fem.linalg.Constrained` checks its own.  The solution on the interiors is not formed.
:func:`condense` gives a level its :class:`Condensed`, or None where condensation does not apply: without
CHOLMOD (cvxopt), with an interface of more than :data:`MAX_INTERFACE` dofs (the dense system's cost grows as
its cube), or unless there are two materials.
"""

from __future__ import annotations

import numpy as np

from .blas import numpy_one_thread
from .linalg import Parts, Pattern, SolverError

__all__ = ["MAX_INTERFACE", "Condensed", "condense"]

#: Levels whose interface has more free dofs than this are solved by :class:`~bondcontact.fem.linalg.Constrained`.
MAX_INTERFACE = 600
#: A sweep's level is condensed when it solves at least this many cases: condensing costs about two of the
#: level's direct solves (the interface ordered last fills the factor: 350k nonzeros against AMD's 193k at the
#: 5k-dof level of Rb/Rp 0.6), each case after it a dense solve of the interface's size.  Measured over Rb/Rp
#: 0.2, 0.6, 1 (alternated in one process, loaded machine): 2, 3, 4 and 5 moduli cost 1.08, 1.02, 0.96 and 0.91
#: times the direct sweep's CPU.
MIN_CASES = 4


def condense(pattern: Pattern, parts: Parts, element_dofs: np.ndarray, subdomains: dict, prescribed: np.ndarray,
             functionals: dict, lame, tol: float = 1e-9) -> Condensed | None:
    """A :class:`Condensed` solver of a level, or None where it does not apply (module docstring).

    ``subdomains``: material -> its elements (columns of ``element_dofs``); ``prescribed``: the prescribed dofs;
    ``functionals``: name -> the prescribed dofs whose reactions are summed (and whose motion a lift may set);
    ``lame(E, nu)``: the Lame constants of ``parts``' coefficients.
    """
    from . import linalg

    if linalg.FACTORISATION != "cholmod" or len(subdomains) != 2:
        return None
    free = np.ones(pattern.n, dtype=bool)
    free[prescribed] = False
    touched = {}
    for name, elements in subdomains.items():
        mask = np.zeros(pattern.n, dtype=bool)
        mask[element_dofs[:, elements].ravel()] = True
        touched[name] = mask
    first, second = touched.values()
    interface = first & second & free
    if not 0 < int(interface.sum()) <= MAX_INTERFACE:
        return None
    return Condensed(pattern, parts, touched, free, interface, functionals, lame, tol)


class Condensed:
    """The condensed solver of one level (module docstring); :meth:`reactions` solves one case.

    Both materials' matrices are factorised as one block-diagonal matrix (each material's free dofs, the
    interface's twice, once in each block): one ordering, analysis and factorisation for both, the interiors
    in AMD's order of the whole, then the two copies of the interface.
    """

    def __init__(self, pattern: Pattern, parts: Parts, touched: dict, free: np.ndarray, interface: np.ndarray,
                 functionals: dict, lame, tol: float):
        from cvxopt import matrix, spmatrix

        self.pattern, self.parts, self.lame, self.tol = pattern, parts, lame, tol
        self.names, self.materials = list(functionals), list(touched)
        row = np.repeat(np.arange(pattern.n, dtype=np.int32), np.diff(pattern.indptr))
        upper = np.flatnonzero(pattern.indices >= row)  # (row g, column h >= g): the lower triangle's (h, g)
        g, h = row[upper], pattern.indices[upper]
        # each functional's rows of the pattern: a material's column of it, by symmetry (positions, columns)
        self.rows_of, self.q_dofs = [], [np.asarray(dofs) for dofs in functionals.values()]
        for dofs in functionals.values():
            pos = np.concatenate([np.arange(pattern.indptr[j], pattern.indptr[j + 1]) for j in np.sort(dofs)])
            self.rows_of.append((pos, pattern.indices[pos]))
        self.keep, rows, cols, self.positions, self.shared, self.inner = [], [], [], [], [], []
        offset = 0
        for mask in touched.values():
            keep = np.flatnonzero(mask & free)
            local = np.full(pattern.n, -1, dtype=np.int64)
            local[keep] = np.arange(offset, offset + keep.size)
            r, c = local[h], local[g]
            mine = np.flatnonzero((r >= 0) & (c >= 0))
            rows.append(r[mine])
            cols.append(c[mine])
            self.positions.append(upper[mine])
            self.keep.append(keep)
            on = interface[keep]
            self.shared.append(offset + np.flatnonzero(on))
            self.inner.append(offset + np.flatnonzero(~on))
            offset += keep.size
        self.n, self.n_shared = offset, int(interface.sum())
        self.starts = np.cumsum([0] + [keep.size for keep in self.keep])[:-1]  # each block's first stacked dof
        # the pattern's rows in order, each row's columns sorted, the blocks one after the other: the triplets
        # come column by column, as cvxopt stores them (checked), so the factor's numbers are the data there
        count = sum(r.size for r in rows)
        A = spmatrix(matrix(np.arange(1.0, count + 1.0)), matrix(np.concatenate(rows)),
                     matrix(np.concatenate(cols)), (self.n, self.n))
        if not np.array_equal(np.asarray(A.V).ravel(), np.arange(1.0, count + 1.0)):
            raise SolverError("condensation: cvxopt reordered the materials' entries")
        self.A = A
        self._ordering = None
        self.by_poisson: dict[tuple, list] = {}

    def ordering(self) -> np.ndarray:
        """The elimination order of the stacked dofs: the interiors in AMD's order, then each block's interface,
        whose block of the factor is then the Cholesky factor of that material's condensed matrix (made once)."""
        if self._ordering is None:
            from cvxopt import amd

            order = np.asarray(amd.order(self.A)).ravel().astype(np.int64)
            shared = np.concatenate(self.shared)
            inside = np.ones(self.n, dtype=bool)
            inside[shared] = False
            self._ordering = np.concatenate([order[inside[order]], shared])
        return self._ordering

    def matrices(self, poissons: dict) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """``[(S, G, H)]`` of each material at unit modulus and its Poisson ratio of ``poissons`` (made once)."""
        key = tuple(float(poissons[name]) for name in self.materials)
        if key not in self.by_poisson:
            self.by_poisson[key] = self._condense(key)
        return self.by_poisson[key]

    def _condense(self, poissons: tuple) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
        from cvxopt import base, cholmod, matrix

        data = [self.parts.combine(dict(zip(((name, "lambda"), (name, "mu")), self.lame(1.0, nu))))
                for name, nu in zip(self.materials, poissons)]
        # each functional's column of each material's matrix (the functionals' dofs are prescribed)
        Cs = [np.column_stack([np.bincount(cols, weights=d[pos], minlength=self.pattern.n)
                               for pos, cols in self.rows_of]) for d in data]
        self.A.V = matrix(np.concatenate([d[pos] for d, pos in zip(data, self.positions)]))
        p = self.ordering()
        n_int, nq = self.n - 2 * self.n_shared, len(self.names)  # the interiors' dofs are eliminated first
        saved = dict(cholmod.options)
        cholmod.options.update({"supernodal": 2, "nmethods": 1, "postorder": False})
        try:
            F = cholmod.symbolic(self.A, p=matrix(p), uplo="L")
        finally:
            cholmod.options.clear()
            cholmod.options.update(saved)
        try:
            cholmod.numeric(self.A, F)
        except ArithmeticError as exc:
            raise SolverError(f"condensation: a material's matrix is not positive definite ({exc})") from exc
        # interior solves of the functionals' columns: L z = P c, the interfaces' part of z dropped, L^T w = z
        stacked = np.zeros((self.n, nq))
        for keep, inner, C, start in zip(self.keep, self.inner, Cs, self.starts):
            stacked[inner] = C[keep[inner - start]]
        B = matrix(np.asfortranarray(stacked[p]))
        cholmod.solve(F, B, sys=4)
        B[n_int:, :] = 0.0
        cholmod.solve(F, B, sys=5)
        Y = np.empty_like(stacked)
        Y[p] = np.asarray(B)
        AY = matrix(0.0, (self.n, nq))
        for k in range(nq):  # the stacked matrix (its lower triangle) times Y, column by column
            base.symv(self.A, matrix(Y[:, k]), AY, offsety=k * self.n)
        AY = np.asarray(AY)
        inner = np.concatenate(self.inner)
        scale = max(float(np.abs(stacked[inner]).max(initial=0.0)), np.finfo(float).tiny)
        if not float(np.abs(AY[inner] - stacked[inner]).max(initial=0.0)) <= self.tol * scale:
            raise SolverError(f"condensation: an interior solve missed its residual {self.tol:.0e}")
        L = cholmod.getfactor(F)  # (the factor is spent: cvxopt hands its numbers over)
        colptr, rows, values = (np.asarray(a).ravel() for a in L.CCS)
        start, stop = int(colptr[n_int]), int(colptr[self.n])
        cols = np.repeat(np.arange(self.n - n_int), np.diff(colptr[n_int:]))
        L22 = np.zeros((self.n - n_int, self.n - n_int))
        L22[rows[start:stop] - n_int, cols] = values[start:stop]
        out, k = [], 0
        for keep, shared, inner, C, start in zip(self.keep, self.shared, self.inner, Cs, self.starts):
            G = C[keep[shared - start]] - AY[shared]
            H = np.array([C[dofs].sum(axis=0) for dofs in self.q_dofs]) - stacked[inner].T @ Y[inner]
            block = L22[k:k + shared.size, k:k + shared.size]
            out.append((numpy_one_thread(lambda b=block: b @ b.T), G, 0.5 * (H + H.T)))
            k += shared.size
        return out

    def reactions(self, moduli: dict, poissons: dict, lift: dict) -> dict:
        """``name -> the summed reaction of that functional`` for materials of ``moduli`` and ``poissons``
        (material -> E, nu) and the prescribed motion ``lift`` (functional name -> its displacement; the other
        prescribed dofs at 0)."""
        from scipy.linalg import cho_factor, cho_solve

        xq = np.array([float(lift.get(name, 0.0)) for name in self.names])
        S = G = R = None
        for name, (Sm, Gm, Hm) in zip(self.materials, self.matrices(poissons)):
            E = moduli[name]
            S = E * Sm if S is None else S + E * Sm
            G = E * Gm if G is None else G + E * Gm
            R = E * Hm if R is None else R + E * Hm
        b = -(G @ xq)
        try:
            x = numpy_one_thread(lambda: cho_solve(cho_factor(S, lower=True, check_finite=False), b,
                                                   check_finite=False))
        except np.linalg.LinAlgError as exc:
            raise SolverError(f"condensation: the interface's matrix is not positive definite ({exc})") from exc
        nb = float(np.linalg.norm(b))
        rel = float(np.linalg.norm(S @ x - b)) / nb if nb > 0.0 else float(np.linalg.norm(S @ x))
        if not rel <= self.tol:
            raise SolverError(f"relative residual {rel:.2e} > {self.tol:.0e} after the condensed solve")
        out = G.T @ x + R @ xq
        return {name: float(v) for name, v in zip(self.names, out)}
