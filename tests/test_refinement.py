"""The one refinement loop and error estimate of every model (bondcontact.fem.refinement), on made-up ladders.

Every number here follows from the ladder given: exact power laws f(s) = f_inf + C s^p (whose order and limit
are known), the Grid Convergence Index of Roache (1998) in the form of Celik et al. (2008, J. Fluids Eng.
130, 078001, "Procedure for estimation and reporting of uncertainty due to discretization in CFD
applications"), written out below independently of the code, and fake ``level_at`` functions whose values
and dof counts are chosen to make one acceptance condition hold and not the other.
"""

import math

import numpy as np
import pytest

from bondcontact.case import BondedPair, ParameterError
from bondcontact.fem.refinement import (GCI_SAFETY_FACTOR, SAFETY_FACTOR, Budget, Estimate, conclude, estimate,
                                        predicted_dofs, refine, refine_many, richardson)
from bondcontact.fem.result import ConvergenceError, Level


def celik(scales, values):
    """Celik et al. (2008), steps 3-5, for the last three levels (phi_1 the finest): (p, phi_ext, GCI_fine).

    p solves p = |ln|eps32/eps21| + q(p)| / ln r21, q(p) = ln((r21^p - s)/(r32^p - s)), s = sign(eps32/eps21),
    by fixed-point iteration; phi_ext = (r21^p phi_1 - phi_2)/(r21^p - 1); GCI = 1.25 |(phi_1 - phi_2)/phi_1| /
    (r21^p - 1).
    """
    h3, h2, h1 = scales[-3:]
    phi3, phi2, phi1 = values[-3:]
    r21, r32 = h2 / h1, h3 / h2
    eps32, eps21 = phi3 - phi2, phi2 - phi1
    s = math.copysign(1.0, eps32 / eps21)
    p = math.log(abs(eps32 / eps21)) / math.log(r21)
    for _ in range(200):
        p = abs(math.log(abs(eps32 / eps21)) + math.log((r21**p - s) / (r32**p - s))) / math.log(r21)
    ext = (r21**p * phi1 - phi2) / (r21**p - 1)
    return p, ext, 1.25 * abs((phi1 - phi2) / phi1) / (r21**p - 1)


# estimate ---------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("scales", [(1.0, 0.5, 0.25), (2.25, 1.5, 1.0), (1.0, 0.6, 0.25), (3.0, 0.4, 0.3)],
                         ids=["ratio 2", "ratio 1.5", "ratios 1.67, 2.4", "ratios 7.5, 1.33"])
@pytest.mark.parametrize("f_inf, C, p", [(2.0, 0.3, 1.7), (5.0, -0.8, 2.3), (-1.0, 0.05, 4.0)])
def test_exact_power_law_gives_its_order_and_limit(scales, f_inf, C, p):
    # f = f_inf + C s^p exactly: the order and the limit are recovered to round-off (brentq's xtol 1e-14 for
    # unequal ratios), the error is SAFETY_FACTOR times the true distance of the finest value, and the GCI is
    # Roache's 1.25 |f2 - f1| / (|f2| (r^p - 1)) with the true p.
    s = np.array(scales)
    f = f_inf + C * s**p
    est = estimate(s, f)
    assert est.order == pytest.approx(p, rel=1e-9)
    assert est.extrapolated == pytest.approx(f_inf, rel=1e-10)
    assert est.value == f[-1]
    assert est.rel_error == pytest.approx(SAFETY_FACTOR * abs(f[-1] - f_inf) / abs(f_inf), rel=1e-8)
    r21 = s[-2] / s[-1]
    assert est.gci == pytest.approx(GCI_SAFETY_FACTOR * abs(f[-1] - f[-2]) / (abs(f[-1]) * (r21**p - 1)), rel=1e-8)
    assert est.change == pytest.approx(abs(f[-1] / f[-2] - 1), rel=1e-12)


@pytest.mark.parametrize("scales", [(1.0, 0.7, 0.45), (1.0, 0.5, 0.25), (2.25, 1.5, 1.0)])
def test_order_limit_and_gci_agree_with_celik_on_a_non_power_law(scales):
    # f = 1 + 0.2 s^2 + 0.05 s^3 is no pure power law, so the three-level order is an "apparent" one; the code
    # (brentq on the ratio of differences) and Celik's fixed-point iteration must find the same p, phi_ext and GCI.
    s = np.array(scales)
    f = 1 + 0.2 * s**2 + 0.05 * s**3
    est = estimate(s, f)
    p, ext, gci = celik(s, f)
    assert est.order == pytest.approx(p, rel=1e-9)
    assert est.extrapolated == pytest.approx(ext, rel=1e-12)
    assert est.gci == pytest.approx(gci, rel=1e-9)


def test_only_the_last_three_levels_count():
    s = np.array([8.0, 4.0, 1.0, 0.5, 0.25])
    f = 3.0 + 0.1 * s**2
    f[:2] = [100.0, -7.0]  # pre-asymptotic nonsense on the coarse levels
    assert estimate(s, f) == estimate(s[-3:], f[-3:])


def test_richardson_is_estimate_on_a_constant_ratio():
    forces = [1 + 0.1 * s**2 for s in (1.0, 0.5, 0.25)]
    est = estimate([1.0, 0.5, 0.25], forces, safety=1.0)
    assert richardson(forces, 0.5, safety=1.0) == (est.extrapolated, est.order, est.rel_error)
    # (f2 - f1) / (r^p - 1) = -0.01875 / 3 = -0.00625: the raw Richardson error of the finest value
    assert est.rel_error == pytest.approx(0.00625 / 1.0, rel=1e-12)
    assert estimate([1.0, 0.5, 0.25], forces, safety=2.0).rel_error == pytest.approx(2 * est.rel_error)


@pytest.mark.parametrize("values", [[1.0, 1.1, 1.05], [1.0, 0.9, 0.95]], ids=["up-down", "down-up"])
def test_oscillating_differences_observe_no_order(values):
    # Not monotone: no order, no limit, no GCI; the error is the last difference relative to the finest value
    # (so such a ladder is accepted only once the last refinement itself moved the value by < rtol).
    est = estimate([1.0, 0.5, 0.25], values)
    assert math.isnan(est.order) and math.isnan(est.extrapolated) and math.isnan(est.gci)
    assert est.rel_error == pytest.approx(abs(values[2] - values[1]) / abs(values[2]), rel=1e-15)


@pytest.mark.parametrize("values", [[1.0, 1.1, 1.3], [1.0, 1.5, 2.0], [1.0, 1.0, 1.2]],
                         ids=["growing", "equal steps", "first step zero"])
def test_differences_that_do_not_shrink_observe_no_order(values):
    est = estimate([1.0, 0.5, 0.25], values)
    assert math.isnan(est.order) and math.isnan(est.extrapolated)
    assert est.rel_error == pytest.approx(abs(values[2] - values[1]) / abs(values[2]), rel=1e-15)


def test_steps_equal_up_to_round_off_are_never_accepted():
    # 1.0, 1.1, 1.2 in binary: the second step is 2e-16 shorter than the first, so an order ~1e-15 is "observed"
    # and the extrapolation runs off to ~1e13; the estimated error is then ~3 (300 %), so no rtol accepts it.
    est = estimate([1.0, 0.5, 0.25], [1.0, 1.1, 1.2])
    assert est.order < 1e-12 and est.rel_error > 1.0 and not est.accepts(0.1)


@pytest.mark.parametrize("values", [[1.2, 1.0, 1.0], [1.0, 1.0, 1.0]])
def test_exactly_converged_ladder(values):
    # The last two levels agree exactly (a field the elements hold): infinite order, zero error, always accepted.
    est = estimate([1.0, 0.5, 0.25], values)
    assert est.order == math.inf and est.rel_error == 0.0 and est.gci == 0.0 and est.change == 0.0
    assert est.extrapolated == 1.0 and est.accepts(1e-15)


def test_short_ladders():
    assert math.isnan(estimate([], []).value)
    one = estimate([1.0], [2.0])
    assert one.value == 2.0 and one.rel_error == math.inf and one.change == math.inf
    two = estimate([1.0, 0.5], [2.0, 2.2])
    assert two.rel_error == math.inf and two.change == pytest.approx(2.2 / 2.0 - 1)
    assert not two.accepts(1.0)  # never accepted on two levels, however close
    with pytest.raises(ValueError, match="3 scales but 2 values"):
        estimate([1.0, 0.5, 0.25], [1.0, 2.0])


def test_accepts_needs_both_conditions():
    assert Estimate(1.0, rel_error=1e-4, change=1e-4).accepts(1e-3)
    assert not Estimate(1.0, rel_error=1e-4, change=2e-3).accepts(1e-3)
    assert not Estimate(1.0, rel_error=2e-3, change=1e-4).accepts(1e-3)
    assert Estimate(1.0, rel_error=1e-3, change=1e-3).accepts(1e-3)  # "at most rtol"


# refine ------------------------------------------------------------------------------------------------------


class FakeLadder:
    """``level_at`` of a made-up model: value ``f(s)``, ``ndofs = n0 * growth**k`` at the k-th level solved."""

    def __init__(self, f, n0=100, growth=4.0):
        self.f, self.n0, self.growth = f, n0, growth
        self.scales: list[float] = []

    def __call__(self, s: float) -> Level:
        ndofs = int(round(self.n0 * self.growth ** len(self.scales)))
        self.scales.append(s)
        return Level(mesh_scale=s, element_order=2, ndofs=ndofs, value=self.f(s), check_value=self.f(s),
                     t_mesh_s=0.5, t_assemble_s=0.25, t_solve_s=0.125)


RTOL = 1e-3


def test_refine_does_not_accept_a_small_estimate_while_the_last_change_is_large():
    # f = 1 + s^8 (order 8, as pre-asymptotic levels can suggest): on s = 1, 0.5, 0.25 the Richardson error is
    # 3 |d2| / (2^8 - 1) / f = 4.6e-5 <= rtol but the last change is 0.5^8 - 0.25^8 = 3.9e-3 > rtol; the fourth
    # level (change 1.5e-5) is accepted.
    ladder = FakeLadder(lambda s: 1 + s**8)
    first = estimate([1.0, 0.5, 0.25], [ladder.f(s) for s in (1.0, 0.5, 0.25)])
    assert first.rel_error <= RTOL < first.change
    ref = refine(ladder, 1.0, 0.5, RTOL)
    assert ladder.scales == [1.0, 0.5, 0.25, 0.125]
    assert ref.converged and ref.limit == "" and ref.estimate.accepts(RTOL) and len(ref.levels) == 4


def test_refine_does_not_accept_a_small_change_while_the_estimate_is_large():
    # f = 1 + 5e-3 s^0.3 (a slow order): from the third level on every change is <= 7.6e-4 < rtol, but the error,
    # 3 |d2| / (2^0.3 - 1) / f ~ 13 x the change (5.3e-3 at the fifth level), stays above rtol; max_levels = 5
    # stops it, unconverged.
    ladder = FakeLadder(lambda s: 1 + 5e-3 * s**0.3, growth=2.0)
    ref = refine(ladder, 1.0, 0.5, RTOL, Budget(max_levels=5))
    assert len(ladder.scales) == 5 and not ref.converged and ref.limit == "max_levels=5"
    for k in range(3, 6):
        est = estimate([lv.mesh_scale for lv in ref.levels[:k]], [lv.value for lv in ref.levels[:k]])
        assert est.change <= RTOL < est.rel_error


def test_refine_accepts_when_both_hold_after_min_levels():
    # at the third level: change 1e-4 (0.25 - 0.0625) = 1.9e-5, error 3 x 1.9e-5 / (2^2 - 1) = 1.9e-5
    ladder = FakeLadder(lambda s: 1 + 1e-4 * s**2)
    assert len(refine(ladder, 1.0, 0.5, RTOL).levels) == 3
    ladder = FakeLadder(lambda s: 1 + 1e-4 * s**2)
    assert len(refine(ladder, 1.0, 0.5, RTOL, min_levels=4).levels) == 4  # accepted at 3, but 4 asked for


class ImbalancedLadder(FakeLadder):
    """A :class:`FakeLadder` whose levels' check values are off by ``imbalance[k]`` (relative) at the k-th level."""

    def __init__(self, f, imbalance, reduced=()):
        super().__init__(f)
        self.imbalance, self.reduced = list(imbalance), set(reduced)

    def __call__(self, s: float) -> Level:
        lv = super().__call__(s)
        k = len(self.scales) - 1
        info = {"solved_by": "reduced"} if k in self.reduced else {}
        return Level(mesh_scale=s, element_order=2, ndofs=lv.ndofs, value=lv.value,
                     check_value=lv.value * (1 + self.imbalance[k]), info=info)


def test_the_estimate_adds_the_largest_imbalance_of_its_three_levels():
    # f = 1 + 1e-4 s^2: Richardson's error 1.9e-5 at the third level (above).  Each level's two reactions
    # disagree by imbalance[k] (the round-off floor): the error must be Richardson's plus the largest of the three
    # levels' (0.5 here), so that at 9.9e-4 + 1.9e-5 > rtol it is not accepted and a fourth level is solved.
    rich = estimate([1.0, 0.5, 0.25], [1 + 1e-4 * s**2 for s in (1.0, 0.5, 0.25)]).rel_error
    for refiner in ("refine", "refine_many"):
        ladder = ImbalancedLadder(lambda s: 1 + 1e-4 * s**2, [1e-9, 9.9e-4, 3e-9, 2e-9, 1e-9])
        if refiner == "refine":
            ref = refine(ladder, 1.0, 0.5, RTOL)
        else:
            ref = refine_many(lambda s, active, f=ladder: {k: f(s) for k in active}, ["a"], 1.0, 0.5, RTOL)["a"]
        assert len(ref.levels) == 4, refiner
        four = estimate([1.0, 0.5, 0.25, 0.125], [1 + 1e-4 * s**2 for s in (1.0, 0.5, 0.25, 0.125)]).rel_error
        assert ref.estimate.rel_error == pytest.approx(four + 9.9e-4, rel=1e-12), refiner
        assert rich + 9.9e-4 > RTOL
    # a reduced level's check is linear in the basis's error (its value quadratic): its imbalance is not added
    ladder = ImbalancedLadder(lambda s: 1 + 1e-4 * s**2, [1e-9, 9.9e-4, 3e-9], reduced={1})
    ref = refine_many(lambda s, active: {k: ladder(s) for k in active}, ["a"], 1.0, 0.5, RTOL)["a"]
    assert len(ref.levels) == 3 and ref.estimate.rel_error == pytest.approx(rich + 3e-9, rel=1e-12)


def test_dof_budget_stops_before_a_level_predicted_to_exceed_it():
    # ndofs 100, 400, ... (x4 per level, as halving the mesh size of a 2D mesh does): after two levels the next is
    # predicted at 400^2 / 100 = 1600 dofs, which is what it would have.
    ladder = FakeLadder(lambda s: 1 + 0.1 * s)
    ref = refine(ladder, 1.0, 0.5, RTOL, Budget(max_dofs=1599))
    assert ladder.scales == [1.0, 0.5] and not ref.converged
    assert ref.limit == "max_dofs=1599 (the next level, mesh_scale 0.25, would have about 1.6e+03 dofs)"
    ladder = FakeLadder(lambda s: 1 + 0.1 * s)
    ref = refine(ladder, 1.0, 0.5, RTOL, Budget(max_dofs=1600))  # a prediction equal to the budget is allowed
    assert [lv.ndofs for lv in ref.levels] == [100, 400, 1600] and ref.limit.startswith("max_dofs=1600")


def test_dof_budget_stops_after_the_first_level_too():
    # after one level of 100 dofs the second is predicted at 100 / 0.5 = 200 (the least a mesh refined by 0.5
    # grows; FakeLadder grows x4): a budget of 199 stops the ladder there instead of solving a level past it
    ladder = FakeLadder(lambda s: 1 + 0.1 * s)
    ref = refine(ladder, 1.0, 0.5, RTOL, Budget(max_dofs=199))
    assert ladder.scales == [1.0] and not ref.converged
    assert ref.limit == "max_dofs=199 (the next level, mesh_scale 0.5, would have about 2e+02 dofs)"
    ladder = FakeLadder(lambda s: 1 + 0.1 * s)  # 200 is within the budget: the second level is solved
    assert refine(ladder, 1.0, 0.5, RTOL, Budget(max_dofs=200)).levels[1].ndofs == 400
    many = refine_many(lambda s, keys: {k: FakeLadder(lambda s: 1 + 0.1 * s)(s) for k in keys}, ["a", "b"],
                       1.0, 0.5, RTOL, Budget(max_dofs=199))
    assert all(len(r.levels) == 1 and r.limit == ref.limit for r in many.values())
    assert predicted_dofs([], 0.5) != predicted_dofs([], 0.5)  # nan: nothing to predict from


@pytest.mark.parametrize("kwargs, name", [({"max_levels": 0}, "max_levels"), ({"max_dofs": True}, "max_dofs"),
                                          ({"max_dofs": 1.5e5}, "max_dofs")])
def test_bad_budgets_are_refused_by_name(kwargs, name):
    with pytest.raises(ParameterError, match=name):
        Budget(**kwargs)


@pytest.mark.parametrize("ratio", [0.0, 1.0, 2.0])
def test_refine_needs_a_ratio_below_one(ratio):
    with pytest.raises(ValueError, match="refinement ratio"):
        refine(FakeLadder(lambda s: 1.0), 1.0, ratio, RTOL)


# conclude ----------------------------------------------------------------------------------------------------

CASE = BondedPair(0.6, 2.0)  # Rp = 7.5 mm, Ep = 60 GPa, h = 0.04 Rp = 0.3 mm


def _conclude(ref, **kwargs):
    return conclude(ref, model="fake", case=CASE, label=CASE.label(), loaded_section="free", started=(0.0, 0.0),
                    **kwargs)


def test_conclude_reports_the_finest_level_and_its_estimate():
    # values 86400 N (+ a vanishing s^2 term): normalised 86400 / (60e9 * 0.0075^2) = 0.0256, stiffness
    # 86400 / 3e-4 = 2.88e8 N/m, by the definitions in FEResult's docstring.
    ladder = FakeLadder(lambda s: 86400.0 * (1 + 1e-6 * s**2))
    ref = refine(ladder, 1.0, 0.5, RTOL)
    res = _conclude(ref)
    finest = ref.levels[-1]
    assert res.converged and res.normal_force_N == finest.value and res.ndofs == finest.ndofs == 1600
    assert res.normal_force_normalised == pytest.approx(0.0256, rel=1e-6)
    assert res.stiffness_N_per_m == pytest.approx(2.88e8, rel=1e-6)
    assert res.estimated_rel_error == ref.estimate.rel_error and res.observed_order == pytest.approx(2.0)
    assert res.extrapolated_force_N == pytest.approx(86400.0, rel=1e-12) and res.gci == ref.estimate.gci
    assert res.midplane_force_N == finest.check_value and res.mesh_scale == 0.25 and res.element_order == 2
    assert res.levels == [lv.as_dict() for lv in ref.levels] and res.case == CASE.as_dict()
    assert res.timings["mesh_s"] == 1.5 and res.timings["assemble_s"] == 0.75 and res.timings["solve_s"] == 0.375


def test_unconverged_ladder_raises_naming_case_error_and_limit():
    ladder = FakeLadder(lambda s: 1 + 5e-3 * s**0.3, growth=2.0)
    ref = refine(ladder, 1.0, 0.5, RTOL, Budget(max_levels=5))
    with pytest.raises(ConvergenceError) as info:
        _conclude(ref)
    msg = str(info.value)
    assert CASE.label() in msg and "rtol=0.001" in msg
    assert f"estimated relative error {ref.estimate.rel_error:.2g}" in msg and ref.estimate.rel_error > RTOL
    assert "refinement stopped by max_levels=5" in msg and "after 5 mesh levels" in msg
    assert info.value.result.converged is False and len(info.value.result.levels) == 5
    flagged = _conclude(ref, allow_unconverged=True)  # the caller's choice: the same result, flagged
    assert flagged.converged is False and flagged.normal_force_N == info.value.result.normal_force_N
