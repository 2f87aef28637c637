"""The two sparse Cholesky factorisations of :class:`bondcontact.fem.linalg.Constrained`: CHOLMOD (cvxopt, the
``fast`` extra) and QDLDL agree to round-off on the models' own matrices, a refactorisation on a reused symbolic
part is what a fresh factorisation gives, small systems keep QDLDL, and a bad choice of factorisation is refused.
"""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest

from bondcontact.case import BondedPair
from bondcontact.fem import fourier, fourier_moduli, linalg
from bondcontact.fem.mesh2d import MeshSizes, mesh_half_model

needs_cvxopt = pytest.mark.skipif(importlib.util.find_spec("cvxopt") is None,
                                  reason="cvxopt not installed (pip install '.[fast]')")


@pytest.fixture(scope="module")
def bending_level():
    """A bending level of about 12k unknowns (above CHOLMOD_MIN_NONZEROS) at Rb/Rp 0.3, Lc/Rp 0.05."""
    case = BondedPair(0.3, 1.0, gap_ratio=0.05)
    am = mesh_half_model(case, 0.5, 2, MeshSizes(), grade_loaded_edge=False)
    stiffness = fourier_moduli.assemble_parts(am.mesh, {"sphere": case.poisson, "bond": case.poisson_bond},
                                              "bending", 2)
    c = fourier.constraints(stiffness.basis, "bending", "free")
    return case, stiffness, c


def forces(solver, stiffness, c, case) -> np.ndarray:
    data = stiffness.data({"sphere": case.Ep, "bond": case.Eb})
    solved = solver.solve_many(data, list(c.motions.values()))
    return np.array([[m @ reaction for m in c.motions.values()] for _, reaction in solved])


@needs_cvxopt
def test_cholmod_and_qdldl_give_the_same_forces(bending_level):
    # Both are backward-stable direct factorisations of the same positive definite block, and each solve is
    # checked to a relative residual of 1e-9 (Constrained's tol); the section forces are linear in the
    # solution, so they may differ by round-off only.  Measured: <= 3.7e-9 relative on the atlas sweeps' levels
    # up to 700k unknowns (benchmarks/bench_factorisation.py), about 1e-12 on this 12k-unknown level.
    case, stiffness, c = bending_level
    out = {}
    for name in ("qdldl", "cholmod"):
        solver = linalg.Constrained(stiffness.pattern, c.D)
        assert solver.keep.size >= linalg.CHOLMOD_MIN_NONZEROS
        solver.factorisation = name
        out[name] = forces(solver, stiffness, c, case)
    scale = np.abs(out["qdldl"]).max()
    np.testing.assert_allclose(out["cholmod"], out["qdldl"], rtol=1e-9, atol=1e-9 * scale)


@needs_cvxopt
def test_a_cholmod_refactorisation_is_a_fresh_factorisation(bending_level):
    # The second modulus on a level reuses the symbolic part (ordering, supernodes) and refactorises the numbers:
    # the result must be what a solver that never saw the first modulus gives, bit for bit.
    case, stiffness, c = bending_level
    other = replace(case, modulus_ratio=10.0)
    reused = linalg.Constrained(stiffness.pattern, c.D)
    reused.factorisation = "cholmod"
    forces(reused, stiffness, c, case)
    again = forces(reused, stiffness, c, other)
    fresh = linalg.Constrained(stiffness.pattern, c.D)
    fresh.factorisation = "cholmod"
    np.testing.assert_array_equal(again, forces(fresh, stiffness, c, other))


def test_small_systems_take_qdldl(bending_level, monkeypatch):
    # Below CHOLMOD_MIN_NONZEROS (the free block's upper triangle) QDLDL is as fast (bench_factorisation.py), so
    # it is used whatever is chosen.
    _, stiffness, c = bending_level
    monkeypatch.setattr(linalg, "FACTORISATION", "cholmod")
    solver = linalg.Constrained(stiffness.pattern, c.D)
    assert solver.factorisation == "cholmod"
    monkeypatch.setattr(linalg, "CHOLMOD_MIN_NONZEROS", solver.keep.size + 1)
    assert linalg.Constrained(stiffness.pattern, c.D).factorisation == "qdldl"
    monkeypatch.setattr(linalg, "CHOLMOD_MIN_NONZEROS", solver.keep.size)
    assert linalg.Constrained(stiffness.pattern, c.D).factorisation == "cholmod"
    monkeypatch.setattr(linalg, "FACTORISATION", "qdldl")
    monkeypatch.setattr(linalg, "CHOLMOD_MIN_NONZEROS", 0)
    assert linalg.Constrained(stiffness.pattern, c.D).factorisation == "qdldl"


def import_with(value: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "BONDCONTACT_FACTORISATION": value}
    return subprocess.run([sys.executable, "-c", "from bondcontact.fem import linalg; print(linalg.FACTORISATION)"],
                          env=env, capture_output=True, text=True, timeout=120, check=False)


def test_the_factorisation_can_be_chosen_and_a_bad_choice_is_refused():
    assert import_with("qdldl").stdout.strip() == "qdldl"
    bad = import_with("superlu")
    assert bad.returncode != 0
    assert "BONDCONTACT_FACTORISATION='superlu'" in bad.stderr and "'cholmod' or 'qdldl'" in bad.stderr
    if importlib.util.find_spec("cvxopt") is not None:
        assert import_with("cholmod").stdout.strip() == "cholmod"
        assert import_with("").stdout.strip() == "cholmod"  # the default where cvxopt is installed


@pytest.mark.parametrize("element", ["normal", "bending", "torsion"])
def test_the_vector_pattern_is_the_scalar_construction(element):
    # Pattern builds a vector element's CSR pattern from its scalar dofs' (k = 2 components for the normal load,
    # 3 for the Fourier mode 1, 1 for torsion): indptr, indices and every element entry's position must be the
    # ones the direct construction (every entry searched) gives, exactly.
    from skfem import Basis

    from bondcontact.fem import axisymmetric

    case = BondedPair(0.3, 1.0, gap_ratio=0.05)
    am = mesh_half_model(case, 1.0, 2, MeshSizes(), grade_loaded_edge=False)
    elem = axisymmetric.element(2) if element == "normal" else fourier.element(element, 2)
    basis = Basis(am.mesh, elem, intorder=4)
    fast = linalg.Pattern(basis.element_dofs, basis.N)
    edofs = np.asarray(basis.element_dofs, dtype=np.int64)
    nloc, nel = edofs.shape
    rows = np.broadcast_to(edofs.T[:, :, None], (nel, nloc, nloc)).ravel()
    cols = np.broadcast_to(edofs.T[:, None, :], (nel, nloc, nloc)).ravel()
    import scipy.sparse as sp

    csr = sp.csr_matrix((np.ones(rows.size), (rows, cols)), shape=(basis.N, basis.N))
    csr.sum_duplicates()
    keys = np.repeat(np.arange(basis.N), np.diff(csr.indptr)) * basis.N + csr.indices
    np.testing.assert_array_equal(fast.indptr, csr.indptr)
    np.testing.assert_array_equal(fast.indices, csr.indices)
    np.testing.assert_array_equal(fast.positions.ravel(), np.searchsorted(keys, rows * basis.N + cols))


@pytest.mark.parametrize("nu", [0.0, 0.25, 0.49])
def test_the_lame_parts_sum_to_the_elasticity_matrices(nu):
    # Every assembly is per subdomain and Lame part (K = sum_m lambda_m K_m^lambda + mu_m K_m^mu): the parts'
    # matrices must give each model's elasticity matrix exactly (integers times lambda and mu).
    from bondcontact.fem import axisymmetric

    lam, mu = axisymmetric.lame(3.0e9, nu)
    D_lam, D_mu = axisymmetric.LAME_MATRICES
    np.testing.assert_array_equal(lam * D_lam + mu * D_mu, axisymmetric.elasticity_matrix(3.0e9, nu))
    for problem in ("torsion", "bending"):
        D_lam, D_mu = fourier.lame_matrices(problem)
        np.testing.assert_array_equal(lam * D_lam + mu * D_mu, fourier.elasticity_matrix(problem, 3.0e9, nu))


def test_the_spread_bound_of_two_lame_combinations():
    # The eigenvalues of F^-1 K for K, F sums of the same PSD parts lie between the extreme coefficient ratios:
    # at equal Poisson ratios that is the ratio of the moduli; a part present in one only gives no bound.
    from bondcontact.fem import axisymmetric

    st = axisymmetric.Stiffness(None, None, {}, {"sphere": 0.25, "bond": 0.25}, 1.0, 0.0)
    a = st.coefficients({"sphere": 1.0, "bond": 1.0})
    b = st.coefficients({"sphere": 3.0, "bond": 1.0})
    assert axisymmetric.spread(b, a) == pytest.approx(3.0)
    c = st.coefficients({"sphere": 1.0, "bond": 1.0}, {"sphere": 0.4, "bond": 0.25})
    lam = [axisymmetric.lame(1.0, nu) for nu in (0.4, 0.25)]
    assert axisymmetric.spread(c, a) == pytest.approx(lam[0][0] / lam[1][0] / (lam[0][1] / lam[1][1]))
    assert axisymmetric.spread(st.coefficients({"sphere": 1.0, "bond": 1.0}, {"sphere": 0.0, "bond": 0.25}), a) is None


def test_the_stacked_parts_combine_and_multiply_as_the_parts_one_by_one(bending_level):
    # Parts stores a level's Lame parts as the rows of one array, so that a stiffness is one matrix-vector
    # product (combine) and the reduced basis's products with every part reuse one CSR matrix (times).  Both
    # must be the part-by-part sums and products: combine to round-off (each entry a dot product of six terms,
    # which BLAS may order and fuse otherwise: both differ from the exact sum by at most gamma_6 sum |c p| <
    # 3.1 eps sum |c p|, Higham's bound, so by 6.2 eps from each other; 8 eps is asserted), times exactly
    # (the same matrix-vector product).
    _, stiffness, _ = bending_level
    parts = stiffness.parts
    assert isinstance(parts, linalg.Parts) and not parts.stack.flags.writeable
    coefficients = {key: 1.0 + k for k, key in enumerate(parts)}
    loop = np.zeros(stiffness.pattern.nnz)
    for key, c in coefficients.items():
        loop += c * parts[key]
    scale = sum(c * np.abs(parts[key]) for key, c in coefficients.items())
    assert np.all(np.abs(parts.combine(coefficients) - loop) <= 8 * np.finfo(float).eps * scale)
    first = next(iter(parts))
    np.testing.assert_array_equal(parts.combine({first: 2.0}), 2.0 * parts[first])  # a missing key counts 0
    with pytest.raises(KeyError):
        parts.combine({("nowhere", "mu"): 1.0})
    X = np.random.default_rng(1).random((stiffness.pattern.n, 2))
    products = parts.times(stiffness.pattern, X)
    for key in parts:
        np.testing.assert_array_equal(products[key], stiffness.pattern.matrix(np.array(parts[key])) @ X)
