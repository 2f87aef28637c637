"""Sparsity patterns of assembled matrices, and data arrays that share one (:class:`Pattern`, :class:`Parts`).

:class:`Pattern` is the CSR sparsity of a mesh's stiffness, built once, into which element matrices are summed
by one ``bincount``, so that matrices of several materials on one mesh share it and a weighted sum of them is
a sum of data arrays; :class:`Parts` keeps those arrays stacked, so that the sum is one product.
:mod:`bondcontact.fem.linalg` re-exports both.
"""

from __future__ import annotations

from collections.abc import Hashable, Iterator, Mapping

import numpy as np
import scipy.sparse as sp

from .blas import numpy_one_thread

__all__ = ["Pattern", "Parts"]


class Pattern:
    """The CSR sparsity of a matrix assembled from element matrices with the dofs ``element_dofs`` (nloc, nel).

    Vector elements whose ``k`` components sit on consecutive dofs (local ``i k + c``, global ``k s + c``, as
    scikit-fem's ``ElementVector`` numbers them) get their pattern from the scalar one by arithmetic, which is
    the same pattern at ``k^2`` times fewer searches (``tests/test_factorisation.py`` checks the two agree).
    """

    def __init__(self, element_dofs: np.ndarray, n: int):
        edofs = np.asarray(element_dofs, dtype=np.int64)
        nloc = edofs.shape[0]
        self.n = n
        self.nloc = nloc
        k = _components(edofs, n)
        if k == 1:
            self.indptr, self.indices, self.positions = _scalar_pattern(edofs, n)
        else:
            self.indptr, self.indices, self.positions = _vector_pattern(edofs, n, k)

    @classmethod
    def from_matrix(cls, K) -> Pattern:
        """The sparsity of an assembled matrix; ``K`` is made canonical (sorted, summed) so its ``data`` fits."""
        K.sum_duplicates()
        out = cls.__new__(cls)
        out.n, out.nloc, out.positions = K.shape[0], None, None
        out.indices, out.indptr = K.indices.astype(np.int32), K.indptr.astype(np.int32)
        return out

    @property
    def nnz(self) -> int:
        return self.indices.size

    def assemble(self, element_matrices: np.ndarray, elements: np.ndarray | None = None) -> np.ndarray:
        """The data array of the sum of ``element_matrices`` (m, nloc, nloc) of ``elements`` (default all)."""
        pos = self.positions if elements is None else self.positions[elements]
        return np.bincount(pos.ravel(), weights=np.reshape(element_matrices, -1), minlength=self.nnz)

    def matrix(self, data: np.ndarray) -> sp.csr_matrix:
        return sp.csr_matrix((data, self.indices, self.indptr), shape=(self.n, self.n))


class Parts(Mapping):
    """Data arrays of one :class:`Pattern`, by key, stored as the rows of one read-only array, so that a linear
    combination of them (:meth:`combine`) is one matrix-vector product.

    A stiffness is a weighted sum of such parts (one per material and Lame constant), formed for every case a
    sweep solves: part by part, six parts of 607k nonzeros took 15 ms, their stack's product 2.0 ms (15 against
    52 ms at 2.2M), on one BLAS thread (:func:`~bondcontact.fem.blas.numpy_one_thread`).  Its rounding is
    BLAS's, the same for every solve that combines the same parts with the same coefficients.
    """

    def __init__(self, keys, nnz: int):
        self._index = {key: i for i, key in enumerate(keys)}
        if len(self._index) != len(keys):
            raise ValueError("Parts: the keys must be distinct")
        self.stack = np.zeros((len(self._index), nnz))

    def set(self, key: Hashable, data: np.ndarray) -> None:
        """Fill the row of ``key`` (before the first :meth:`freeze`)."""
        self.stack[self._index[key]] = data

    def freeze(self) -> Parts:
        self.stack.setflags(write=False)
        return self

    def __getitem__(self, key: Hashable) -> np.ndarray:
        return self.stack[self._index[key]]

    def __iter__(self) -> Iterator:
        return iter(self._index)

    def __len__(self) -> int:
        return len(self._index)

    def times(self, pattern: Pattern, X: np.ndarray) -> dict:
        """``key -> K_key @ X`` for every part (``K_key`` the matrix of ``pattern`` with the part's data).

        One CSR matrix whose ``data`` is set to each row in turn: built from a row directly, scipy would copy
        it (a view of a much larger array is copied when a sparse matrix is made of it, ``_prune_array``).
        """
        M = pattern.matrix(np.zeros(pattern.nnz))
        out = {}
        for key, i in self._index.items():
            M.data = self.stack[i]
            out[key] = M @ X
        return out

    def combine(self, coefficients: Mapping) -> np.ndarray:
        """``sum_k coefficients[k] * self[k]`` (keys not given count 0; a key that is not a part raises KeyError)."""
        c = np.zeros(len(self._index))
        for key, value in coefficients.items():
            c[self._index[key]] = value
        return numpy_one_thread(lambda: c @ self.stack)


def _components(edofs: np.ndarray, n: int) -> int:
    """The number k (3 or 2) of components on consecutive dofs, local ``i k + c`` at global ``k s + c``; else 1."""
    nloc = edofs.shape[0]
    for k in (3, 2):
        if nloc % k or n % k:
            continue
        blocks = edofs.reshape(nloc // k, k, -1)
        if np.all(blocks[:, 0] % k == 0) and np.array_equal(blocks, blocks[:, :1] + np.arange(k)[None, :, None]):
            return k
    return 1


def _scalar_pattern(edofs: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(indptr, indices, positions)``: the CSR pattern (sorted columns) and each element entry's position.

    The element entries' keys ``row n + column`` sorted once: the distinct keys are the pattern in CSR order,
    and each entry's position is the rank of its key among them (3.4 -> 2.5 ms at 2.6k dofs, 13.3 -> 10.1 ms at
    9.3k, against a CSR matrix summed from the entries and searched for each; the same arrays,
    ``tests/test_factorisation.py``).  The sort is of the keys with each entry's index packed into their low bits
    (equal keys then in the order of their entries, which the ranks do not see): numpy sorts values 4-5 times
    faster than it argsorts them (2.05 -> 1.41 ms for the scalar pattern of a 5.1k-dof level).
    """
    nloc, nel = edofs.shape
    rows = np.broadcast_to(edofs.T[:, :, None], (nel, nloc, nloc)).ravel()
    cols = np.broadcast_to(edofs.T[:, None, :], (nel, nloc, nloc)).ravel()
    keys = rows * np.int64(n) + cols
    bits = max(1, int(keys.size - 1).bit_length())
    if int(n) ** 2 < 2 ** (63 - bits):  # each key with its index in the low bits: a sort of values, not an argsort
        packed = np.sort((keys << bits) | np.arange(keys.size, dtype=np.int64))
        order, ordered = packed & ((1 << bits) - 1), packed >> bits
    else:
        order = np.argsort(keys)
        ordered = keys[order]
    first = np.empty(ordered.size, dtype=bool)
    first[:1] = True
    np.not_equal(ordered[1:], ordered[:-1], out=first[1:])
    distinct = ordered[first]
    positions = np.empty(keys.size, dtype=np.int32)
    positions[order] = np.cumsum(first) - 1
    indptr = np.concatenate([[0], np.cumsum(np.bincount(distinct // n, minlength=n))])
    return indptr.astype(np.int32), (distinct % n).astype(np.int32), positions.reshape(nel, nloc * nloc)


def _vector_pattern(edofs: np.ndarray, n: int, k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`_scalar_pattern` of ``k`` components on consecutive dofs, from the pattern of the scalar dofs ``s``.

    Row ``k s + a`` holds the columns ``k t + b`` of every ``t`` in scalar row ``s`` and every ``b``, sorted:
    the scalar row's columns interleaved, the same for every ``a``; it starts at ``k^2 indptr_s[s] + a k
    len_s[s]``, and the entry ``(k s + a, k t + b)`` sits ``k (p_s - indptr_s[s]) + b`` further on, ``p_s`` the
    scalar entry's position.  In 32-bit integers while the nonzeros fit (a third less time than in 64 bits
    with a gather per entry, 12.8 -> 9.3 ms at 5k unknowns; the same arrays, ``tests/test_factorisation.py``).
    """
    nloc, nel = edofs.shape
    m = nloc // k
    s_of = edofs[::k].T // k  # (nel, m): each element's scalar dofs
    iptr_s, ind_s, pos_s = _scalar_pattern(np.ascontiguousarray(s_of.T), n // k)
    length = np.diff(iptr_s)
    nnz = k * k * int(iptr_s[-1])
    it = np.int32 if nnz < 2**31 - 1 else np.int64
    iptr_s, ind_s, length = iptr_s.astype(it), ind_s.astype(it), length.astype(it)
    a = np.arange(k, dtype=it)
    starts = (k * k * iptr_s[:-1, None] + a[None, :] * (k * length[:, None])).ravel()  # row k s + a
    indptr = np.concatenate([starts, np.array([nnz], dtype=it)])
    # the j-th entry of row k s + a is entry j + k indptr_s[s] of the scalar rows' interleaved columns
    block = (k * ind_s[:, None] + a[None, :]).ravel()
    shift = np.repeat((k * iptr_s[:-1, None] - starts.reshape(-1, k)).ravel(), np.repeat(k * length, k))
    indices = block[np.arange(nnz, dtype=it) + shift]
    rel = pos_s.reshape(nel, m, m) - iptr_s[s_of][:, :, None]  # rank of t in row s
    base = (k * k * iptr_s[s_of])[:, :, None] + a[None, None, :] * (k * length[s_of])[:, :, None]  # (nel, m, k)
    # (nel, m, k, m) broadcast once, then each of the k columns of a node written into it: a broadcast over all five
    # axes, two of them of length k, was three times slower (1.02 against 0.33 ms at 5k unknowns; the same array)
    node_positions = base[:, :, :, None] + k * rel[:, :, None, :]
    positions = np.empty((*node_positions.shape, k), dtype=node_positions.dtype)
    for b in range(k):
        positions[..., b] = node_positions + b
    return (indptr.astype(np.int32), indices.astype(np.int32),
            positions.reshape(nel, nloc * nloc).astype(np.int32, copy=False))
