r"""Static condensation of a level onto the dofs its materials share: a sweep's moduli on one level.

A level's stiffness is ``K = sum_m mu_m M_m(lambda_m / mu_m)``: each material's matrix (its
:class:`~bondcontact.fem.axisymmetric.Stiffness` Lame parts at ``mu = 1`` and the material's ratio
``lambda / mu``, a function of its Poisson ratio alone), scaled by its shear modulus.  A free dof is in one
material's interior (the dofs of its elements only) or on the interface ``I`` (dofs of two materials or more),
and the interiors of two materials never meet in an element.  Eliminating each material's interior,

.. math::  S_m = M_{II} - M_{Ii} M_{ii}^{-1} M_{iI}, \qquad
           \Big(\sum_m \mu_m S_m\Big) x_I = -\sum_m \mu_m G_m X ,

leaves a dense system of the interface's size (a few hundred unknowns where the level has tens of thousands)
whose matrices do not depend on the moduli: ``S_m`` (on material m's part of the interface), and ``G_m`` and
``H_m``, the couplings of the interface and of the functionals ``W`` (weights on prescribed dofs: a section's
rigid motion, or the indicator of the dofs whose reactions are summed) that the elimination leaves.  For lifts
``x_Q = W X`` (the other prescribed dofs at 0) the functionals' reactions ``W^T K x`` are
``sum_m mu_m (G_m^T x_I + H_m X)``, so a case of a sweep costs that dense solve instead of a sparse
factorisation of the level.  A material's matrices depend on its own Poisson ratio only, so they are made once
per material and Poisson ratio (not per combination of them: an atlas job's nine Poisson pairs have five
ratios per material), and once per material where it has no Lame-lambda part (torsion).  Making them costs
about a direct solve of that material's part of the level, its matrix factorised by CHOLMOD with the interface
ordered last, so that the factor's last block is the Cholesky factor of ``S_m`` (``S_m = L_22 L_22^T``), and
the functionals' interior solves by those factors.  So only a sweep condenses, on a level where it solves at
least :data:`MIN_CASES` cases (the sweeps of :func:`~bondcontact.fem.axisymmetric.solve_cases`,
:func:`~bondcontact.fem.fourier_moduli.solve_cases` and :func:`~bondcontact.fem.fourier_pair.solve_cases`);
a single case keeps its direct solve.

The reactions are the direct solve's to round-off (tests/test_condensed.py); the interior solves' residuals and
the dense one's are checked as :class:`~bondcontact.fem.linalg.Constrained` checks its own.  The solution on
the interiors is not formed.  :func:`condense` gives a level its :class:`Condensed`, or None where condensation
does not apply: without CHOLMOD (cvxopt), with an interface of more than :data:`MAX_INTERFACE` dofs (the
condensed matrices' memory grows as its square, the dense solve as its cube), or with fewer than two materials.
"""

from __future__ import annotations

import numpy as np

from .blas import numpy_one_thread
from .linalg import Parts, Pattern, SolverError

__all__ = ["DIRECT_MAX_INTERFACE", "MAX_INTERFACE", "MIN_CASES", "POISSON_FIELDS", "REDUCED_CASES_PER_CONDENSATION",
           "Condensed", "condense", "condense_sweep", "functional"]

#: No level with a larger interface (free dofs) is condensed: each material's condensed matrix is kept on the
#: whole interface per Poisson ratio (8 n^2 bytes: 20 MB at 1600, 15 of them for an atlas job's full pair).
MAX_INTERFACE = 1600
#: A level the sweep factorises case by case (or any level of the half model's normal sweep) is condensed only
#: up to this interface: beyond it, it is solved by :class:`~bondcontact.fem.linalg.Constrained` (or that
#: sweep's reduced basis, where :meth:`Condensed.beats_reduced` does not hold).
DIRECT_MAX_INTERFACE = 600
#: A sweep's level is condensed when it solves at least this many cases per Poisson-ratio pair: condensing costs
#: about two of the level's direct solves (the interface ordered last fills the factor: 350k nonzeros against
#: AMD's 193k at the 5k-dof level of Rb/Rp 0.6), each case after it a dense solve of the interface's size.
#: Measured over Rb/Rp 0.2, 0.6, 1 (alternated in one process, loaded machine): 2, 3, 4 and 5 moduli cost
#: 1.08, 1.02, 0.96 and 0.91 times the direct sweep's CPU.  With several Poisson ratios each material is
#: condensed once per ratio of its own (:meth:`Condensed.pays`).
MIN_CASES = 4
#: A level the sweep would solve in its certified reduced basis is condensed instead when condensing pays
#: (:meth:`Condensed.pays`) and it has at least this many cases per condensation times ``(n / 1000)^3``, ``n``
#: the interface's dofs (:meth:`Condensed.beats_reduced`): the condensations are a fixed cost, each case a dense
#: solve growing as ``n^3``, against the basis's factorisations of its misses.  Measured on the 43 reduced-basis
#: levels of nine default-grid geometries at Rj/Ri 2 (Rb/Ri 0.045, 0.27, 0.92 x Lc/Ri 0.001, 0.0173, 0.3; each
#: level's 7-81 cases solved both ways in one process, CPU time): condensing cost 0.21-0.79 of the basis where
#: this rule condenses (39 levels), 0.96-1.07 on the four it leaves (7-30 cases at interfaces of 750-1262 dofs).
REDUCED_CASES_PER_CONDENSATION = 1.5


#: each material's Poisson ratio among a case's fields (the half model's materials and the full pair's)
POISSON_FIELDS = {"sphere": "poisson", "sphere_i": "poisson", "sphere_j": "partner_poisson", "bond": "poisson_bond"}


def condense_sweep(make, pattern: Pattern, cases, reduced_levels: bool = False) -> Condensed | None:
    """A sweep's condensed solver of a level (``make()``, the level's :func:`condense`), or None: below
    :data:`MIN_CASES` cases (:class:`~bondcontact.case.BondedPair`) and where :meth:`Condensed.pays` says it does
    not pay.  On a level the sweep would solve in a certified reduced basis
    (:func:`bondcontact.fem.reduced.applies`) only where it is cheaper (:meth:`Condensed.beats_reduced`); its
    values there are exact (to round-off) instead of the basis's, within its certificate (rtol/100) of them, and
    their estimates no longer carry the certificate.  The half model's normal sweep (``reduced_levels``)
    condenses every level of at most :data:`DIRECT_MAX_INTERFACE` interface dofs from :data:`MIN_CASES` cases,
    whatever their Poisson ratios, as it did when the packaged atlases were checked against it, and larger ones
    by the same rule as the others."""
    from .reduced import applies

    if len(cases) < MIN_CASES:
        return None
    on_reduced = applies(pattern, len(cases))
    condensed = make()
    if condensed is None:
        return None
    poissons = [{name: getattr(c, POISSON_FIELDS[name]) for name in condensed.lam_parts} for c in cases]
    if condensed.n_shared <= DIRECT_MAX_INTERFACE and (reduced_levels or not on_reduced):
        return condensed if reduced_levels or condensed.pays(poissons) else None
    if not on_reduced:
        return None
    return condensed if condensed.pays(poissons) and condensed.beats_reduced(poissons) else None


def functional(n: int, dofs: np.ndarray, values=1.0) -> np.ndarray:
    """The weights of a functional of a level of ``n`` dofs: ``values`` on ``dofs`` (1: their reactions summed)."""
    w = np.zeros(n)
    w[np.asarray(dofs)] = values
    return w


def condense(pattern: Pattern, parts: Parts, element_dofs: np.ndarray, subdomains: dict, prescribed: np.ndarray,
             functionals: dict, lame, tol: float = 1e-9) -> Condensed | None:
    """A :class:`Condensed` solver of a level, or None where it does not apply (module docstring).

    ``subdomains``: material -> its elements (columns of ``element_dofs``); ``prescribed``: the prescribed dofs;
    ``functionals``: name -> its weights on the prescribed dofs (a vector of the level's length,
    :func:`functional`), whose reactions are asked for and whose multiples a lift is;
    ``lame(E, nu)``: the Lame constants of ``parts``' coefficients.
    """
    from . import linalg

    if linalg.FACTORISATION != "cholmod" or len(subdomains) < 2:
        return None
    free = np.ones(pattern.n, dtype=bool)
    free[prescribed] = False
    touched, count = {}, np.zeros(pattern.n, dtype=np.int64)
    for name, elements in subdomains.items():
        mask = np.zeros(pattern.n, dtype=bool)
        mask[element_dofs[:, elements].ravel()] = True
        touched[name] = mask
        count += mask
    interface = (count >= 2) & free
    if not 0 < int(interface.sum()) <= MAX_INTERFACE:
        return None
    W = np.column_stack([np.asarray(w, dtype=float) for w in functionals.values()])
    if np.any(W[free] != 0.0):
        raise ValueError("condense: a functional has weights on free dofs")
    return Condensed(pattern, parts, touched, free, interface, list(functionals), W, lame, tol)


class _Material:
    """One material's part of a level: its free dofs, their lower triangle as a cvxopt matrix whose numbers are
    replaced per Poisson ratio, its interface's places in the level's interface, and its elimination order."""

    def __init__(self, pattern: Pattern, g: np.ndarray, h: np.ndarray, upper: np.ndarray, mask: np.ndarray,
                 free: np.ndarray, interface: np.ndarray, slots: np.ndarray, row: np.ndarray, stack: np.ndarray,
                 support: np.ndarray):
        import scipy.sparse as sp
        from cvxopt import matrix, spmatrix

        self.keep = np.flatnonzero(mask & free)
        local = np.full(pattern.n, -1, dtype=np.int64)
        local[self.keep] = np.arange(self.keep.size)
        r, c = local[h], local[g]
        mine = np.flatnonzero((r >= 0) & (c >= 0))
        self.positions = upper[mine]
        on = interface[self.keep]
        self.shared, self.inner = np.flatnonzero(on), np.flatnonzero(~on)
        self.slots = slots[self.keep[self.shared]]  # each shared dof's place in the level's interface
        rr = r[mine]
        self.shifted = np.flatnonzero((rr == c[mine]) & on[np.maximum(rr, 0)])  # the interface's diagonal entries
        self.shift_order = np.argsort(np.argsort(rr[self.shifted]))  # ... in the order of self.shared
        self.n = self.keep.size
        # the pattern's rows in order, each row's columns sorted: the triplets come column by column, as cvxopt
        # stores them (checked), so the factor's numbers are the data there
        count = mine.size
        A = spmatrix(matrix(np.arange(1.0, count + 1.0)), matrix(r[mine]), matrix(c[mine]), (self.n, self.n))
        if not np.array_equal(np.asarray(A.V).ravel(), np.arange(1.0, count + 1.0)):
            raise SolverError("condensation: cvxopt reordered a material's entries")
        self.A = A
        # the level's entries the material's matrix needs: its lower triangle's (positions) and the columns of
        # the functionals' support (dofs where W has weights), so that a Poisson ratio combines the material's
        # two Lame parts on those entries only and its functionals' columns are K[:, support] W[support]: the
        # same products summed in the same order as the whole level's K W (the other terms are exact zeros)
        cols = pattern.indices
        on_support = np.zeros(pattern.n, dtype=bool)
        on_support[support] = True
        by_column = np.flatnonzero(on_support[cols] & mask[row] & mask[cols])
        needed = np.zeros(pattern.nnz, dtype=bool)
        needed[self.positions] = True
        needed[by_column] = True
        rank = np.cumsum(needed) - 1  # an entry's place among the needed ones
        self.stack = np.ascontiguousarray(stack[:, needed])  # (lambda, mu) parts on those entries
        self.at_positions, self.at_columns = rank[self.positions], rank[by_column]
        local_column = np.full(pattern.n, -1, dtype=np.int64)
        local_column[support] = np.arange(support.size)
        indptr = np.zeros(pattern.n + 1, dtype=np.int64)
        np.cumsum(np.bincount(row[by_column], minlength=pattern.n), out=indptr[1:])
        self.columns = sp.csr_matrix((np.zeros(by_column.size), local_column[cols[by_column]], indptr),
                                     shape=(pattern.n, support.size))
        self._ordering = None
        self.by_ratio: dict = {}  # lambda / mu (None without a lambda part) -> (S, G, H) at mu = 1

    def ordering(self) -> np.ndarray:
        """The elimination order of the material's free dofs: its interior in AMD's order, then its interface,
        whose block of the factor is then the Cholesky factor of its condensed matrix (made once)."""
        if self._ordering is None:
            from cvxopt import amd

            order = np.asarray(amd.order(self.A)).ravel().astype(np.int64)
            inside = np.ones(self.n, dtype=bool)
            inside[self.shared] = False
            self._ordering = np.concatenate([order[inside[order]], self.shared])
        return self._ordering


class Condensed:
    """The condensed solver of one level (module docstring); :meth:`forces` solves one case for several lifts,
    :meth:`reactions` for one.  Each material's free dofs are factorised on their own: one ordering and
    analysis per material, the numbers once per Poisson ratio."""

    def __init__(self, pattern: Pattern, parts: Parts, touched: dict, free: np.ndarray, interface: np.ndarray,
                 names: list, W: np.ndarray, lame, tol: float):
        self.pattern, self.parts, self.lame, self.tol = pattern, parts, lame, tol
        self.names, self.W = names, W
        self.n_shared = int(interface.sum())
        #: material -> whether it has a Lame-lambda part (its condensed matrices then depend on its Poisson ratio)
        self.lam_parts = {name: bool(np.any(parts[(name, "lambda")])) for name in touched}
        self._split, self._materials = (touched, free, interface), None
        self._work = None  # forces()'s arrays

    @property
    def materials(self) -> dict:
        """Material -> its :class:`_Material`, made when first asked for (after :meth:`pays` and
        :meth:`beats_reduced`, which need only the interface's size and :attr:`lam_parts`)."""
        if self._materials is None:
            pattern, (touched, free, interface) = self.pattern, self._split
            row = np.repeat(np.arange(pattern.n, dtype=np.int32), np.diff(pattern.indptr))
            upper = np.flatnonzero(pattern.indices >= row)  # (row g, column h >= g): the lower triangle's (h, g)
            g, h = row[upper], pattern.indices[upper]
            slots = np.full(pattern.n, -1, dtype=np.int64)
            slots[interface] = np.arange(self.n_shared)
            support = np.flatnonzero(np.any(self.W != 0.0, axis=1))
            self._materials = {
                name: _Material(pattern, g, h, upper, mask, free, interface, slots, row,
                                np.stack([self.parts[(name, "lambda")], self.parts[(name, "mu")]]), support)
                for name, mask in touched.items()}
            self._support = support
        return self._materials

    def pays(self, poissons: list[dict]) -> bool:
        """Whether condensing pays for a sweep of cases with these Poisson ratios (material -> nu, one dict per
        case): at least :data:`MIN_CASES` cases per level's worth of condensations (the rule measured on the half
        model's normal sweeps at one Poisson pair), each material condensed once per Poisson ratio of its own
        (once if it has no lambda part), the level's materials together one level's worth."""
        return len(poissons) >= MIN_CASES * self.needed(poissons) / len(self.lam_parts)

    def needed(self, poissons: list[dict]) -> int:
        """How many material matrices a sweep of cases with these Poisson ratios condenses (:meth:`pays`)."""
        return sum(len({float(p[name]) for p in poissons}) if lam else 1 for name, lam in self.lam_parts.items())

    def beats_reduced(self, poissons: list[dict]) -> bool:
        """Whether condensing is cheaper than the certified reduced basis for a sweep of these cases (Poisson
        ratios as :meth:`pays` takes them): :data:`REDUCED_CASES_PER_CONDENSATION` cases per condensation times
        the cube of the interface's size in thousands of dofs."""
        return len(poissons) >= REDUCED_CASES_PER_CONDENSATION * self.needed(poissons) * (self.n_shared / 1000.0) ** 3

    @property
    def condensations(self) -> int:
        """How many material matrices were condensed (one per material and Poisson ratio that needs one)."""
        return sum(len(m.by_ratio) for m in self.materials.values())

    def _ratio(self, name: str, nu: float) -> tuple[float | None, float]:
        """``(key, lambda / mu)`` of material ``name`` at Poisson ratio ``nu``: the key None without a lambda part."""
        lam, mu = self.lame(1.0, float(nu))
        return (lam / mu, lam / mu) if self.lam_parts[name] else (None, 0.0)

    def matrices(self, name: str, nu: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(S, G, H)`` of material ``name`` at ``mu = 1`` and its Poisson ratio ``nu`` (made once), ``S`` and
        ``G`` on the level's whole interface (zero outside the material's part of it)."""
        key, ratio = self._ratio(name, nu)
        material = self.materials[name]
        if key not in material.by_ratio:
            material.by_ratio[key] = self._condense(name, material, ratio)
        return material.by_ratio[key]

    def _condense(self, name: str, m: _Material, ratio: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        from cvxopt import base, cholmod, matrix

        data = numpy_one_thread(lambda: np.array([ratio, 1.0]) @ m.stack)  # the material's entries (_Material)
        m.columns.data = data[m.at_columns]
        C = m.columns @ self.W[self._support]  # each functional's column of the material's matrix
        values = data[m.at_positions]
        # the interface's diagonal shifted by delta: a material alone may have rigid motions that only the
        # other materials hold (the full pair's bond: its axial translation), so that S_m is singular; the
        # shift changes only the factor's last block, L_22 L_22^T = S_m + delta I, and is taken off again
        # (round-off of delta's size, that of S_m's own entries: delta is M_II's largest diagonal entry)
        delta = values[m.shifted].copy()
        values[m.shifted] += delta
        m.A.V = matrix(values)
        p = m.ordering()
        n_int, nq = m.n - m.shared.size, self.W.shape[1]  # the interior's dofs are eliminated first
        saved = dict(cholmod.options)
        cholmod.options.update({"supernodal": 2, "nmethods": 1, "postorder": False})
        try:
            F = cholmod.symbolic(m.A, p=matrix(p), uplo="L")
        finally:
            cholmod.options.clear()
            cholmod.options.update(saved)
        try:
            cholmod.numeric(m.A, F)
        except ArithmeticError as exc:
            raise SolverError(f"condensation: a material's matrix is not positive definite ({exc})") from exc
        # interior solves of the functionals' columns: L z = P c, the interface's part of z dropped, L^T w = z
        local = np.zeros((m.n, nq))
        local[m.inner] = C[m.keep[m.inner]]
        B = matrix(np.asfortranarray(local[p]))
        cholmod.solve(F, B, sys=4)
        B[n_int:, :] = 0.0
        cholmod.solve(F, B, sys=5)
        Y = np.empty_like(local)
        Y[p] = np.asarray(B)
        AY = matrix(0.0, (m.n, nq))
        for k in range(nq):  # the material's matrix (its lower triangle) times Y, column by column
            base.symv(m.A, matrix(Y[:, k]), AY, offsety=k * m.n)
        AY = np.asarray(AY)
        scale = max(float(np.abs(local[m.inner]).max(initial=0.0)), np.finfo(float).tiny)
        if not float(np.abs(AY[m.inner] - local[m.inner]).max(initial=0.0)) <= self.tol * scale:
            raise SolverError(f"condensation: an interior solve missed its residual {self.tol:.0e}")
        L = cholmod.getfactor(F)  # (the factor is spent: cvxopt hands its numbers over)
        colptr, rows, values = (np.asarray(a).ravel() for a in L.CCS)
        start, stop = int(colptr[n_int]), int(colptr[m.n])
        cols = np.repeat(np.arange(m.n - n_int), np.diff(colptr[n_int:]))
        L22 = np.zeros((m.n - n_int, m.n - n_int))
        L22[rows[start:stop] - n_int, cols] = values[start:stop]
        Sm = numpy_one_thread(lambda: L22 @ L22.T)
        Sm[np.diag_indices_from(Sm)] -= delta[m.shift_order]
        H = self.W.T @ C - local[m.inner].T @ Y[m.inner]
        # S and G on the whole interface (the material's rows and columns of it), so that a case only adds
        S, G = np.zeros((self.n_shared, self.n_shared)), np.zeros((self.n_shared, nq))
        S[np.ix_(m.slots, m.slots)] = Sm
        G[m.slots] = C[m.keep[m.shared]] - AY[m.shared]
        return S, G, 0.5 * (H + H.T)

    def forces(self, moduli: dict, poissons: dict, X: np.ndarray) -> np.ndarray:
        """``R[q, s]``: the reaction of functional q (:attr:`names`' order) for the lift ``W X[:, s]`` (the
        other prescribed dofs at 0), materials of ``moduli`` and ``poissons`` (material -> E, nu).

        The interface's matrix is summed and factorised in arrays kept across cases (a level's sweep solves
        hundreds of them; the same products and LAPACK calls as fresh arrays would take)."""
        from scipy.linalg.lapack import dpotrf, dpotrs

        X = np.asarray(X, dtype=float).reshape(len(self.names), -1)
        if self._work is None:
            n = self.n_shared
            self._work = (np.empty((n, n)), np.empty((n, n)), np.empty((n, n), order="F"))
        S, scaled, factor = self._work
        G = R = None
        for k, name in enumerate(self.lam_parts):
            Sm, Gm, Hm = self.matrices(name, poissons[name])
            mu = self.lame(moduli[name], poissons[name])[1]
            if k == 0:
                np.multiply(Sm, mu, out=S)
                G, R = mu * Gm, mu * Hm
            else:
                np.multiply(Sm, mu, out=scaled)
                S += scaled
                G += mu * Gm
                R += mu * Hm
        b = -(G @ X)

        def solve():
            np.copyto(factor, S)  # Fortran order, as LAPACK takes it (cho_factor copied S so)
            c, info = dpotrf(factor, lower=1, clean=0, overwrite_a=1)
            if info != 0:
                raise np.linalg.LinAlgError(f"{info}-th leading minor not positive definite")
            x, info = dpotrs(c, b, lower=1)
            if info != 0:
                raise ValueError(f"illegal value in {-info}-th argument of dpotrs")
            return x, S @ x - b

        try:
            x, residual = numpy_one_thread(solve)
        except np.linalg.LinAlgError as exc:
            raise SolverError(f"condensation: the interface's matrix is not positive definite ({exc})") from exc
        nb = np.linalg.norm(b, axis=0)
        res = np.linalg.norm(residual, axis=0)
        for k in range(b.shape[1]):
            rel = res[k] / nb[k] if nb[k] > 0.0 else res[k]
            if not rel <= self.tol:
                raise SolverError(f"relative residual {rel:.2e} > {self.tol:.0e} after the condensed solve")
        return G.T @ x + R @ X

    def reactions(self, moduli: dict, poissons: dict, lift: dict) -> dict:
        """``name -> the reaction of that functional`` for the lift ``sum_q lift[q] W_q`` (functional name ->
        its multiple; the other prescribed dofs at 0)."""
        X = np.array([float(lift.get(name, 0.0)) for name in self.names])
        out = self.forces(moduli, poissons, X)[:, 0]
        return {name: float(v) for name, v in zip(self.names, out)}
