"""The certified reduced basis of a sweep's large levels (bondcontact.fem.reduced).

Every check here compares with exact (factorised) solves on the same level: the bound must hold for each
reduced case, the reduced energy must be an upper bound (Galerkin), and a sweep that uses the basis must
agree with single solves within the estimates it reports.
"""

from dataclasses import replace

import numpy as np
import pytest

from bondcontact.case import BondedPair
from bondcontact.fem import axisymmetric as ax
from bondcontact.fem import condensed, fourier, fourier_moduli, reduced
from bondcontact.fem.linalg import Constrained

CASE = BondedPair(0.3, 1.0, 0.05)
MODULI = (0.01, 0.1, 0.5, 1.0, 2.0, 10.0, 100.0)
POISSONS = ((0.25, 0.25), (0.1, 0.3), (0.4, 0.2))


def _cases():
    return [replace(CASE, modulus_ratio=m, poisson=p, poisson_bond=b) for (p, b) in POISSONS for m in MODULI]


def test_the_trace_constant_is_three_halves_for_the_3d_strain():
    # (tr eps)^2 <= 3 (eps_rr^2 + eps_zz^2 + eps_tt^2) (Cauchy-Schwarz) and D_mu puts 2 on each normal strain:
    # D_lambda <= 3/2 D_mu, with equality for a pure dilatation.  Torsion has no lambda part.
    assert reduced.trace_constant(*ax.LAME_MATRICES) == pytest.approx(1.5, rel=1e-12)
    assert reduced.trace_constant(*fourier.lame_matrices("mode1")) == pytest.approx(1.5, rel=1e-12)
    assert reduced.trace_constant(*fourier.lame_matrices("torsion")) == 0.0


def _free_block(level, coefficients):
    data = np.zeros(level.stiffness.pattern.nnz)
    for key, c in coefficients.items():
        data += c * level.stiffness.parts[key]
    K = level.stiffness.pattern.matrix(data)
    return level.constrained._free_block(K).toarray()


def test_the_coercivity_ratio_bounds_the_generalised_eigenvalues_of_an_assembled_level():
    # K(new) >= alpha K(ref) on the free dofs: the smallest eigenvalue of K(ref)^-1 K(new), computed densely on a
    # coarse level, is at least alpha (to round-off), for moduli over four decades and Poisson ratios 0.1-0.45.
    from scipy.linalg import eigh

    level = ax.build_level(CASE, 1.0, 1, "free", ax.MeshSizes())
    assert level.constrained.size < 2500  # dense eigenvalues stay cheap
    rng = np.random.default_rng(7)
    c = reduced.trace_constant(*ax.LAME_MATRICES)
    for _ in range(6):
        (E1, E2), (n1, n2, n3, n4) = 10 ** rng.uniform(-2, 2, 2), rng.uniform(0.1, 0.45, 4)
        new = level.stiffness.coefficients({"sphere": 1.0, "bond": E1}, {"sphere": n1, "bond": n2})
        ref = level.stiffness.coefficients({"sphere": 1.0, "bond": E2}, {"sphere": n3, "bond": n4})
        least = eigh(_free_block(level, new), _free_block(level, ref), eigvals_only=True, subset_by_index=[0, 0])[0]
        alpha = reduced.coercivity_ratio(new, ref, c)
        assert 0.0 < alpha <= least * (1 + 1e-8)


def test_a_bad_switch_is_refused_naming_it(monkeypatch):
    monkeypatch.setenv("BONDCONTACT_REDUCED_BASIS", "maybe")
    with pytest.raises(ValueError, match="BONDCONTACT_REDUCED_BASIS='maybe'.*'on' or 'off'"):
        reduced._enabled()
    monkeypatch.setenv("BONDCONTACT_REDUCED_BASIS", "off")
    assert reduced._enabled() is False


@pytest.mark.parametrize("problem", ["normal", "bending"])
def test_each_reduced_solve_is_an_upper_bound_within_its_certificate(problem):
    # Galerkin: the reduced energy u_N^T K u_N exceeds the exact one by ||u_N - u||_K^2, which the certificate
    # bounds.  Both checked against an exact factorisation on the same level, for every case the basis
    # accepted (a loose rtol of 1e-3 so that most are: the check must not be vacuous).
    if problem == "normal":
        level = ax.build_level(CASE, 0.5, 2, "free", ax.MeshSizes())
        stiffness, solver, matrices = level.stiffness, level.constrained, ax.LAME_MATRICES

        def motions(case):
            x = np.zeros(stiffness.pattern.n)
            x[level.loaded_z] = -case.u
            return [x]
    else:
        shared = fourier_moduli._SharedLevel(CASE, "bending", 0.5, 2, "free", ax.MeshSizes())
        stiffness = shared.stiffness
        c, solver, *_ = shared._class("bending")
        matrices = fourier.lame_matrices("mode1")

        def motions(case):
            return list(c.motions.values())
    basis = reduced.ReducedBasis(solver, stiffness.pattern, stiffness.parts, reduced.trace_constant(*matrices), 1e-3)
    exact = Constrained(stiffness.pattern, np.flatnonzero(~solver.free))
    checked = 0
    for case in _cases():
        moduli, poissons = {"sphere": case.Ep, "bond": case.Eb}, {"sphere": case.poisson, "bond": case.poisson_bond}
        got = basis.solve_many(stiffness.coefficients(moduli, poissons), motions(case))
        want = exact.solve_many(stiffness.data(moduli, poissons), motions(case))
        for (x, Kx), (y, Ky) in zip(got, want):
            e_reduced, e_exact = float(x @ Kx), float(y @ Ky)
            if basis.last == "factorised":
                assert e_reduced == pytest.approx(e_exact, rel=1e-10)
                continue
            checked += 1
            assert e_reduced >= e_exact * (1 - 1e-11)
            assert e_reduced - e_exact <= basis.last_bound * e_reduced * (1 + 1e-8) + 1e-11 * e_exact
    assert checked >= 5 and basis.counts["factorised"] < len(_cases())


def test_a_sweep_on_reduced_levels_agrees_with_single_solves_within_its_estimates(monkeypatch):
    # With the basis on every level of two or more cases (threshold lowered), each swept value agrees with the
    # case's single solve within the larger of the two estimates, and the estimate includes the bound.  A
    # dense sweep (nine moduli within a factor 4), where the basis certifies most cases.  Condensation off: the
    # half model's sweeps use the basis only where they cannot condense (fem.condensed: no CHOLMOD, or an
    # interface too large for its cost rule).
    monkeypatch.setattr(reduced, "REDUCED_MIN_NNZ", 0)
    monkeypatch.setattr(condensed, "MIN_CASES", float("inf"))
    cases = [replace(CASE, modulus_ratio=float(m)) for m in np.geomspace(0.5, 2.0, 9)]
    swept = ax.solve_cases(cases, rtol=1e-2)
    used = [lv["info"].get("solved_by") for r in swept for lv in r.levels]
    assert "reduced" in used
    for case, result in zip(cases, swept):
        alone = ax.solve(case, rtol=1e-2)
        tol = max(result.estimated_rel_error, alone.estimated_rel_error)
        assert result.stiffness_N_per_m == pytest.approx(alone.stiffness_N_per_m, rel=tol)
        bounds = [lv["info"].get("reduced_bound", 0.0) for lv in result.levels[-3:]]
        assert result.estimated_rel_error >= max(bounds)


def test_the_order_starts_spread_then_walks_to_neighbours():
    # the first case is the one nearest the middle of the (log) coefficients; the next ones the farthest
    # from those chosen: here the two ends of the modulus range.
    cases = [replace(CASE, modulus_ratio=m) for m in (0.01, 0.1, 1.0, 10.0, 100.0)]
    seq = reduced.order([reduced.case_coefficients(c) for c in cases], seeds=3)
    assert seq[0] == 2 and set(seq[1:3]) == {0, 4} and sorted(seq) == list(range(5))


def test_the_shear_memo_does_not_serve_one_switch_setting_to_the_other(monkeypatch):
    # the registry keeps the last shear sweep (the coupling reads it); its values depend on the switch, so
    # a sweep asked with the basis off after one with it on is solved anew, not served from the memo
    from bondcontact.fem import loads

    cases = [replace(CASE, modulus_ratio=m) for m in (0.5, 2.0)]
    calls = []
    real = fourier_moduli.solve_cases
    monkeypatch.setattr(fourier_moduli, "solve_cases", lambda *a, **k: calls.append(1) or real(*a, **k))
    for enabled in (True, False, False):
        monkeypatch.setattr(reduced, "ENABLED", enabled)
        loads.fe_stiffness_cases(cases, "shear", 1e-2)
    assert len(calls) == 2


@pytest.mark.parametrize("load", ["torsion", "bending", "shear"])
def test_a_full_pair_sweep_on_reduced_levels_agrees_with_single_solves(monkeypatch, load):
    # The full pair's lateral sweep (three materials, six Lame parts) with the basis on every level: within
    # the larger estimate of each case's single solve, and some level reduced.  Condensation off: seven cases
    # at one Poisson pair condense a level of a small interface rather than reduce it (fem.condensed's rule).
    from bondcontact.fem import fourier_pair

    monkeypatch.setattr(reduced, "REDUCED_MIN_NNZ", 0)
    monkeypatch.setattr(condensed, "MIN_CASES", float("inf"))
    pair = BondedPair(0.5, 1.0, 0.05, partner_radius_ratio=2.0, partner_modulus_ratio=0.5)
    cases = [replace(pair, modulus_ratio=float(m)) for m in np.geomspace(0.5, 2.0, 7)]
    swept = fourier_pair.solve_cases(cases, load, rtol=1e-2)
    assert "reduced" in [lv["info"].get("solved_by") for r in swept for lv in r.levels]
    for case, result in zip(cases, swept):
        alone = fourier_pair.solve(case, load, rtol=1e-2)
        tol = max(result.estimated_rel_error, alone.estimated_rel_error)
        assert result.stiffness == pytest.approx(alone.stiffness, rel=tol)


def test_the_full_pairs_reduced_normal_force_is_within_its_certificate():
    # Both sections of the full pair move, so one section's reaction is linear in the reduced solution's
    # error; the reduced level reports the energy's force, (u_i F_i + u_j F_j)/(u_i + u_j), whose error the
    # certificate bounds (Galerkin: quadratic).  Against exact solves on the same level, with a loose
    # tolerance (1e-3) so that most cases are reduced.
    from bondcontact.fem import axisymmetric_pair

    pair = BondedPair(0.5, 1.0, 0.05, partner_radius_ratio=2.0, partner_modulus_ratio=0.5)
    level = axisymmetric_pair.build_level(pair, 0.5)
    exact = axisymmetric_pair.build_level(pair, 0.5)
    level.reduced = reduced.ReducedBasis(level.constrained, level.stiffness.pattern, level.stiffness.parts,
                                         reduced.trace_constant(*ax.LAME_MATRICES), 1e-3)
    checked = 0
    for case in _cases():
        case = replace(case, partner_radius_ratio=2.0, partner_modulus_ratio=0.5, partner_poisson=case.poisson)
        got, _, _, _ = axisymmetric_pair._forces(level, case, case.u, case.u)
        want, _, _, _ = axisymmetric_pair._forces(exact, case, case.u, case.u)
        if level.reduced.last == "reduced":
            checked += 1
            assert 0.0 <= got / want - 1 <= level.reduced.last_bound * (1 + 1e-6) + 1e-12
    assert checked >= 5


@pytest.mark.parametrize("load", ["bending", "shear"])
def test_the_full_pairs_reduced_lateral_values_are_within_their_certificate(load):
    # A full-pair sweep solves only the relative motions (fem.fourier_pair.sweep_motions) and, on a reduced
    # level, reads the stiffness as the relative motion's energy and the shear's coupling M_i from the 2 x 2
    # work-conjugate forms of the relative translation and rotation (fem.fourier_pair.sweep_values): Galerkin
    # forms, whose errors are at most bound * E_a for the energy and bound * sqrt(E_u E_v) for a cross form
    # (|e_u^T K e_v| <= ||e_u|| ||e_v||, each ||e||^2 <= bound * E).  Against exact solves on the same level,
    # with a loose tolerance (1e-3) so that most cases are reduced; the other section's reaction (the check)
    # is linear in the error and is not held to it.
    from bondcontact.fem import fourier_pair as fp
    from bondcontact.fem.mesh2d import MeshSizes

    pair = BondedPair(0.5, 1.0, 0.05, partner_radius_ratio=2.0, partner_modulus_ratio=0.5)
    z = fp.centres(pair)
    level, exact = (fp._SharedLevel(pair, load, 1.0, 2, "free", MeshSizes()) for _ in range(2))
    level.reduced = reduced.ReducedBasis(level.solver, level.stiffness.pattern, level.stiffness.parts,
                                         reduced.trace_constant(*fourier.lame_matrices("mode1")), 1e-3)
    motions = list(fp.sweep_motions(load, level.problem).values())
    Ti = np.linalg.inv(np.column_stack([*motions, *fp.rigid_motions(z).values()])) if load == "shear" else None
    checked = 0
    for case in _cases():
        case = replace(case, partner_radius_ratio=2.0, partner_modulus_ratio=0.5, partner_poisson=case.poisson)
        F = level.forces(case)
        got = fp.sweep_values(load, level.problem, F, z, galerkin=True)
        want = fp.sweep_values(load, level.problem, exact.forces(case), z, galerkin=False)
        if level.reduced.last != "reduced":
            assert got[:2] == pytest.approx(want[:2], rel=1e-9)  # factorised: the exact solve's forces
            continue
        checked += 1
        bound = level.reduced.last_bound * (1 + 1e-6) + 1e-12
        assert 0.0 <= got[0] / want[0] - 1 <= bound
        if load == "shear":
            E = np.diag(np.column_stack(motions).T @ exact.forces(case))
            allowed = bound * (abs(Ti[0, 1]) * E[0] + abs(Ti[1, 1]) * np.sqrt(E[0] * E[1]))
            assert abs(got[2] - want[2]) <= allowed * (1 + 1e-6)
            assert abs(got[2] - want[2]) > 0.0  # a reduced solve, not the exact one
    assert checked >= 5
