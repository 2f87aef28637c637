"""A sweep's condensed levels (bondcontact.fem.condensed) compute what the direct solve computes, to round-off."""

import numpy as np
import pytest

from bondcontact.case import BondedPair
from bondcontact.fem import axisymmetric as ax
from bondcontact.fem import condensed, linalg

pytestmark = pytest.mark.skipif(linalg.FACTORISATION != "cholmod", reason="condensation needs CHOLMOD (cvxopt)")


def _both(level, case, s):
    """``(condensed, direct)``: the Level of ``case`` on ``level`` by each solver."""
    level.condensed = level.condense()
    assert level.condensed is not None
    got, _ = ax._solve_assembled(level, False, case, s, 2)
    level.condensed = None
    want, _ = ax._solve_assembled(level, False, case, s, 2)
    return got, want


@pytest.mark.parametrize("lam,s,section", [(0.6, 0.5, "free"), (1.0, 1.0, "free"), (0.2, 1.0, "clamped"),
                                           (0.05, 1.0, "free"), (0.3, 1.0, "free")])
def test_the_condensed_reactions_are_the_direct_solves(lam, s, section):
    # Both reactions (the loaded section's, the value, and the mid-plane's, its check) over four decades of
    # Ep/Eb each way and Poisson ratios up to 0.45, on a cusp (Rb/Rp 1), a clamped section, a small bond and
    # a thin one with the structured layer (Lc/Rp 0.003): the two solvers' round-off apart (largest measured
    # 7.5e-10, at Ep/Eb 1e3 and Rb/Rp 0.05, where the direct solve's own reactions disagree by 5.7e-10).
    gap = 0.003 if lam == 0.3 else 0.07
    level = ax.build_level(BondedPair(lam, 2.0, gap_ratio=gap), s, 2, section, ax.MeshSizes())
    for m, nu_p, nu_b in ((2.0, 0.2, 0.2), (0.5, 0.3, 0.25), (1e-3, 0.2, 0.45), (1e3, 0.45, 0.0)):
        case = BondedPair(lam, m, gap_ratio=gap, poisson=nu_p, poisson_bond=nu_b)
        got, want = _both(level, case, s)
        assert got.value == pytest.approx(want.value, rel=1e-9)
        assert got.check_value == pytest.approx(want.check_value, rel=1e-9)
        assert got.ndofs == want.ndofs


def test_each_material_is_condensed_once_per_poisson_ratio_and_a_moduli_ratio_is_its_own():
    # a material's condensed matrices depend on its own Poisson ratio alone: the sphere's one ratio and the
    # bond's two make three condensations for the six cases
    level = ax.build_level(BondedPair(0.6, 2.0), 1.0, 2, "free", ax.MeshSizes())
    level.condensed = level.condense()
    values = [ax._solve_assembled(level, False, BondedPair(0.6, m, poisson_bond=nu), 1.0, 2)[0].value
              for nu in (0.2, 0.3) for m in (0.5, 2.0, 5.0)]
    assert level.condensed.condensations == 3
    assert len(set(values)) == len(values)
    # a second solve at the same moduli is the same solve
    again = ax._solve_assembled(level, False, BondedPair(0.6, 5.0, poisson_bond=0.3), 1.0, 2)[0].value
    assert again == values[-1]


def test_a_sweep_condenses_its_levels_and_gets_the_single_solves():
    # From MIN_CASES cases on a level the sweep condenses: each case gets the levels, the force (to round-off)
    # and the estimate of its solve alone.  Fewer cases keep the direct solve, bit for bit
    # (tests/test_speed.py).
    ratios = [0.5, 1.0, 2.0, 5.0]
    assert len(ratios) >= condensed.MIN_CASES
    swept = ax.solve_moduli(BondedPair(0.6, 2.0), ratios, rtol=1e-2)
    for ratio, result in zip(ratios, swept):
        ax.LEVELS.clear()
        alone = ax.solve(BondedPair(0.6, ratio), rtol=1e-2)
        assert [lv["ndofs"] for lv in result.levels] == [lv["ndofs"] for lv in alone.levels]
        assert result.normal_force_N == pytest.approx(alone.normal_force_N, rel=1e-9)
        assert [lv["value"] for lv in result.levels] == pytest.approx([lv["value"] for lv in alone.levels],
                                                                      rel=1e-9)
        assert result.estimated_rel_error == pytest.approx(alone.estimated_rel_error, rel=1e-6)
    assert len({r.normal_force_N for r in swept}) == len(ratios)


def test_condensation_does_not_apply_without_cholmod_or_beyond_its_interface(monkeypatch):
    level = ax.build_level(BondedPair(0.6, 2.0), 2.0, 2, "free", ax.MeshSizes())
    assert level.condense() is not None
    monkeypatch.setattr(condensed, "MAX_INTERFACE", level.condense().n_shared - 1)
    assert level.condense() is None
    monkeypatch.undo()
    monkeypatch.setattr(linalg, "FACTORISATION", "qdldl")
    assert level.condense() is None


def test_a_failed_interior_solve_is_an_error(monkeypatch):
    # the residual of the interior solves is checked: a wrong factor does not pass silently
    level = ax.build_level(BondedPair(0.6, 2.0), 2.0, 2, "free", ax.MeshSizes())
    solver = level.condense()
    from cvxopt import cholmod

    real = cholmod.solve

    def wrong(F, B, sys=0):
        real(F, B, sys=sys)
        if sys == 5:
            B[0, :] = B[0, :] * 2.0 + 1.0

    monkeypatch.setattr(cholmod, "solve", wrong)
    with pytest.raises(linalg.SolverError, match="interior solve"):
        solver.matrices("sphere", 0.2)
    assert np.isfinite(level.stiffness.parts.stack).all()
