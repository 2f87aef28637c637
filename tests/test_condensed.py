"""A sweep's condensed levels (bondcontact.fem.condensed) compute what the direct solve computes, to round-off."""

from dataclasses import replace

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


# --- the Fourier loads and the full pair (fem.fourier_moduli, fem.fourier_pair, fem.axisymmetric_pair) ---

#: (Ep/Eb, nu_p, nu_b): four decades of Ep/Eb each way, Poisson ratios from 0 to 0.45
MATERIALS = ((2.0, 0.2, 0.2), (0.5, 0.3, 0.25), (1e-3, 0.2, 0.45), (1e3, 0.45, 0.0))
#: (Rb/Ri, Lc/Ri, mesh scale): a bond of moderate size, a cusp and a thin layer (the structured one)
GEOMETRIES = ((0.3, 0.07, 1.0), (1.0, 0.07, 1.0), (0.3, 0.003, 1.0))


def _agree(got: float, want: float, check: float) -> None:
    # The two solvers' round-off apart: within 1e-9 relative, or within ten times the direct solve's own
    # round-off where that is larger, measured by its equilibrium (its two reactions of one stiffness,
    # ``check``, which agree in exact arithmetic; at Ep/Eb 1e3 up to 4e-9 here): the reactions are differences
    # of large nodal forces whose rounding grows with the moduli's contrast, in either solver.
    own = abs(check - want) / abs(want)
    assert got == pytest.approx(want, rel=1e-9 + 10.0 * own)


@pytest.mark.parametrize("lam,gap,s", GEOMETRIES)
@pytest.mark.parametrize("load", ["torsion", "bending", "shear"])
@pytest.mark.parametrize("section", ["free", "clamped"])
def test_the_half_models_condensed_fourier_classes_are_the_direct_solves(lam, gap, s, load, section):
    # The load's stiffness and its mid-plane check by the condensed solver (functionals: the section motions
    # and their mid-plane counterparts) and by the class's factorisation on the same level.  (The clamped
    # bending class's translation is a rigid motion: its forces are round-off in both, not compared.)
    from bondcontact.fem import fourier
    from bondcontact.fem import fourier_moduli as fm

    level = fm._SharedLevel(BondedPair(lam, 1.0, gap_ratio=gap), load, s, 2, section, fm.MeshSizes())
    c, *_ = level._class(load)
    functionals = {**{("motion", i): m for i, m in c.motions.items()},
                   **{("midplane", i): m for i, m in c.midplane.items()}}
    solver = fm.condense_level(level.stiffness, level.am.mesh, c.D, functionals)
    assert solver is not None
    for m, nu_p, nu_b in MATERIALS:
        case = BondedPair(lam, m, gap_ratio=gap, poisson=nu_p, poisson_bond=nu_b)
        got = fm.condensed_forces(solver, {"sphere": case.Ep, "bond": case.Eb}, {"sphere": nu_p, "bond": nu_b}, c)
        want = level.solve(case, (load,))[load]
        (value, check), (v_want, c_want) = fourier.own_force(load, got), fourier.own_force(load, want)
        _agree(value, v_want, c_want)
        _agree(check, c_want, v_want)


def _pair(lam, gap, m=1.0, nu_p=0.25, nu_b=0.25):
    return BondedPair(lam, m, gap_ratio=gap, poisson=nu_p, poisson_bond=nu_b, partner_poisson=nu_p,
                      partner_radius_ratio=2.0)


@pytest.mark.parametrize("lam,gap,s", GEOMETRIES)
@pytest.mark.parametrize("load", ["torsion", "bending", "shear"])
def test_the_full_pairs_condensed_fourier_forces_are_the_direct_solves(lam, gap, s, load):
    # Three materials, the bond alone free to rotate and translate (its interface's diagonal shifted for its
    # factorisation, fem.condensed): the stiffness, its check from the other section and the coupling.
    from bondcontact.fem import fourier_pair as fp

    level = fp._SharedLevel(_pair(lam, gap), load, s, 2, "free", fp.MeshSizes())
    solver = level.condense()
    assert solver is not None and len(solver.materials) == 3
    z = fp.centres(_pair(lam, gap))
    for m, nu_p, nu_b in MATERIALS:
        case = _pair(lam, gap, m, nu_p, nu_b)
        level.condensed = solver
        got = fp.sweep_values(load, level.problem, level.forces(case), z, galerkin=False)
        level.condensed = None
        want = fp.sweep_values(load, level.problem, level.forces(case), z, galerkin=False)
        _agree(got[0], want[0], want[1])
        _agree(got[1], want[1], want[0])
        if load == "shear":
            _agree(got[2], want[2], want[2] * (want[1] / want[0]))


@pytest.mark.parametrize("lam,gap,s", GEOMETRIES)
@pytest.mark.parametrize("section", ["free", "clamped"])
def test_the_full_pairs_condensed_normal_force_is_the_direct_solve(lam, gap, s, section):
    from bondcontact.fem import axisymmetric_pair as ap

    level = ap.build_level(_pair(lam, gap), s, 2, section)
    solver = level.condense()
    assert solver is not None
    for m, nu_p, nu_b in MATERIALS:
        case = _pair(lam, gap, m, nu_p, nu_b)
        level.condensed = solver
        got, _ = ap.solve_assembled(level, False, case, s, 2)
        level.condensed = None
        want, _ = ap.solve_assembled(level, False, case, s, 2)
        _agree(got.value, want.value, want.check_value)
        _agree(got.check_value, want.check_value, want.value)


def test_condensing_pays_per_poisson_ratio_of_each_material():
    # each material is condensed once per Poisson ratio of its own, once without a lambda part (torsion);
    # MIN_CASES cases per level's worth of condensations (all materials once)
    level = ax.build_level(BondedPair(0.6, 2.0), 2.0, 2, "free", ax.MeshSizes())
    solver = level.condense()
    one = [{"sphere": 0.2, "bond": 0.3}] * condensed.MIN_CASES
    assert solver.pays(one) and not solver.pays(one[:-1])
    two = [{"sphere": 0.2, "bond": nu} for nu in (0.1, 0.3)] * condensed.MIN_CASES
    assert solver.pays(two[:6]) and not solver.pays(two[:5])
    solver.lam_parts = dict.fromkeys(solver.lam_parts, False)
    assert solver.pays(two[:4])


@pytest.mark.parametrize("model,load", [("half", "torsion"), ("half", "bending"), ("half", "shear"),
                                        ("pair", "normal"), ("pair", "torsion"), ("pair", "bending"),
                                        ("pair", "shear")])
def test_a_condensed_sweep_gets_the_single_solves(model, load, monkeypatch):
    # Six moduli at one Poisson pair: the sweep condenses its levels (those it would factorise case by case),
    # and each case gets the levels, the value (to round-off) and the estimate (its round-off absolute, as a
    # difference of levels' values over the value) of its solve alone.
    from bondcontact.fem import axisymmetric_pair, fourier, fourier_moduli, fourier_pair

    calls = []
    real = condensed.Condensed.forces
    monkeypatch.setattr(condensed.Condensed, "forces", lambda self, *a: calls.append(1) or real(self, *a))
    ratios = [0.3, 0.6, 1.0, 2.0, 5.0, 10.0]
    base = _pair(0.3, 0.07) if model == "pair" else BondedPair(0.3, 1.0, gap_ratio=0.07)
    cases = [replace(base, modulus_ratio=m) for m in ratios]
    if model == "pair" and load == "normal":
        swept, alone = axisymmetric_pair.solve_cases(cases, rtol=1e-2), [axisymmetric_pair.solve(c, rtol=1e-2)
                                                                         for c in cases]
    elif model == "pair":
        swept = fourier_pair.solve_cases(cases, load, rtol=1e-2)
        alone = [fourier_pair.solve(c, load, rtol=1e-2, lateral=False) for c in cases]
    else:
        swept = fourier_moduli.solve_cases(cases, load, rtol=1e-2, lateral=False)
        alone = [fourier.solve(c, load, rtol=1e-2, lateral=False) for c in cases]
    # (a level the sweep solves in its reduced basis is not condensed: its values are within their certificate,
    # tests/test_reduced.py)
    assert calls
    for result, single in zip(swept, alone):
        assert [lv["ndofs"] for lv in result.levels] == [lv["ndofs"] for lv in single.levels]
        exact = [k for k, lv in enumerate(result.levels) if "solved_by" not in lv["info"]]
        assert len(exact) >= 2
        assert [result.levels[k]["value"] for k in exact] == pytest.approx(
            [single.levels[k]["value"] for k in exact], rel=1e-9)
        if len(exact) == len(result.levels):
            assert result.estimated_rel_error == pytest.approx(single.estimated_rel_error, rel=1e-6, abs=1e-9)
