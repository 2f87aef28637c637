"""The analytical models against numbers worked by hand from the paper's equations, and their limits."""

import numpy as np
import pytest

from bondcontact import analytical as an
from bondcontact.case import BondedPair

PI = np.pi


def test_eq4_bond_radius_uses_the_smaller_sphere():
    # Eq. 4: Rb = lam * min(Ri, Rj) = 0.5 * min(2, 3) = 1
    assert an.bond_radius(2.0, 3.0, 0.5) == pytest.approx(1.0)
    assert an.bond_radius(3.0, 2.0, 0.5) == pytest.approx(1.0)


def test_eq10_particle_stiffness_paper_scale():
    # Eq. 10: k = alpha E R = 4 * 60e9 Pa * 7.5e-3 m = 1.8e9 N/m
    assert an.particle_stiffness(60e9, 7.5e-3) == pytest.approx(1.8e9)
    # Eq. 9: two equal springs in series give half: 0.9e9 N/m
    assert an.unbonded_stiffness(7.5e-3, 7.5e-3, 60e9, 60e9) == pytest.approx(0.9e9)


def test_eq14_series_is_eq9_with_a_third_spring():
    # Eq. 14 with ki = 2, kj = 3, kc = 6: 2*3*6 / (3*6 + 2*6 + 2*3) = 36/36 = 1
    assert an.series_stiffness(2.0, 3.0, 6.0) == pytest.approx(1.0)
    assert an.series_stiffness(2.0, np.inf) == pytest.approx(2.0)  # a rigid spring adds nothing
    assert an.series_stiffness(2.0, 0.0) == 0.0  # a spring of zero stiffness breaks the chain


def test_eq11_rod():
    # Eq. 11: Eb Ab / Lb = 2 Pa * 3 m^2 / 4 m = 1.5 N/m
    assert an.rod_stiffness(2.0, 3.0, 4.0) == pytest.approx(1.5)


def test_equal_unit_spheres_by_hand():
    # Ri = Rj = 1 m, Ei = Ej = 1 Pa, alpha = 4: ki = kj = 4, Kpn = 4*4/(4+4) = 2 (Eqs. 9-10).
    # lam = 1: Rb = 1, Ab = pi; Eb = 2/pi so Eb Ab = 2.
    # PC (Eqs. 7-11): Lb = 2, Kbn = 2/2 = 1, K = 2 + 1 = 3.
    # PKN (Eqs. 12-14), Lc = 0.5: kc = 2/0.5 = 4, series(4, 4, 4) = 4/3; Lb = 2 - 0.5 = 1.5, 2/1.5 = 4/3; K = 8/3.
    Eb = 2 / PI
    assert an.unbonded_stiffness(1, 1, 1, 1) == pytest.approx(2.0)
    assert an.parallel_bond_stiffness(1, 1, 1, 1, Eb, 1.0) == pytest.approx(3.0)
    assert an.interface_stiffness(1, 1, 1, 1, Eb, 1.0, 0.5) == pytest.approx(8 / 3)


def test_unequal_spheres_by_hand_and_symmetric():
    # Ri = 1, Rj = 3, Ei = Ej = 1, alpha = 4: ki = 4, kj = 12, Kpn = 48/16 = 3.
    # lam = 0.5: Rb = 0.5 * min(1, 3) = 0.5, Ab = pi/4; Eb = 4/pi so Eb Ab = 1.
    # PC: Lb = 1 + 3 = 4, K = 3 + 1/4 = 3.25.
    # PKN, Lc = 1: kc = 1/1 = 1, series = 1/(1/4 + 1/12 + 1) = 3/4; Lb = 4 - 1 = 3; K = 3/4 + 1/3 = 13/12.
    Eb = 4 / PI
    assert an.parallel_bond_stiffness(1, 3, 1, 1, Eb, 0.5) == pytest.approx(3.25)
    assert an.interface_stiffness(1, 3, 1, 1, Eb, 0.5, 1.0) == pytest.approx(13 / 12)
    # i <-> j: swap radii, moduli (and Poisson's ratios) together, on arrays
    Ri, Rj = np.array([1.0, 2.0, 5.0]), np.array([3.0, 0.5, 5.0])
    Ei, Ej = np.array([1.0, 7.0, 2.0]), np.array([4.0, 1.0, 3.0])
    pairs = [
        (lambda i, j: an.unbonded_stiffness(i[0], j[0], i[1], j[1])),
        (lambda i, j: an.parallel_bond_stiffness(i[0], j[0], i[1], j[1], 0.3, 0.7)),
        (lambda i, j: an.interface_stiffness(i[0], j[0], i[1], j[1], 0.3, 0.7, 0.1)),
        (lambda i, j: an.neck_stiffness(i[0], j[0], i[1], j[1], 0.3, 0.7, 0.1, i[2], j[2])),
        (lambda i, j: an.hertz_force(i[0], j[0], i[1], j[1], i[2], j[2], 0.01)),
    ]
    sphere_i, sphere_j = (Ri, Ei, 0.2), (Rj, Ej, 0.3)
    for f in pairs:
        np.testing.assert_allclose(f(sphere_i, sphere_j), f(sphere_j, sphere_i), rtol=1e-14)


def test_paper_case_normalised_by_hand():
    # Two equal spheres, Ep/Eb = m = 2, lam = 0.5, Lc/R = 0.07, h/R = 0.04, alpha = 4.
    # Fn/(E R^2) = (h/R) * K/(E R) with
    #   PC:  K/(ER) = alpha/2 + pi lam^2/(2 m) = 2 + pi/16 = 2.196350  -> 0.0878540
    #   PKN: K/(ER) = 1/(2/alpha + (Lc/R) m/(pi lam^2)) + pi lam^2/(m (2 - Lc/R))
    #             = 1/(0.5 + 0.14/0.785398) + 0.785398/3.86 = 1.474374 + 0.203471 = 1.677845 -> 0.0671138
    #   unbonded: alpha/2 = 2 -> 0.08; the paper's F = 0.08 * Rp/1e-3 m = 0.08 * 7.5 = 0.6 m
    s = an.equal_sphere_summary(BondedPair(bond_radius_ratio=0.5, modulus_ratio=2.0))
    assert s["force_normalised_pc"] == pytest.approx(0.0878540, rel=1e-6)
    assert s["force_normalised_pkn"] == pytest.approx(0.0671138, rel=1e-6)
    assert s["force_normalised_unbonded"] == pytest.approx(0.08)
    assert s["force_paper_unbonded"] == pytest.approx(0.6)
    # dimensional: Fn = 0.08 * Ep Rp^2 = 0.08 * 60e9 * 5.625e-5 = 2.7e5 N; stiffness Fn/h = 2.7e5/3e-4 = 9e8 N/m
    assert s["normal_force_unbonded"] == pytest.approx(2.7e5)
    assert s["stiffness_unbonded"] == pytest.approx(9e8)


def test_hertz_reference_by_hand():
    # Ri = Rj = 2: R* = 1. E = 1, nu = 0: E* = 1/(1 + 1) = 1/2. h = 0.25: h^1.5 = 0.125.
    # F = 4/3 * 1/2 * sqrt(1) * 0.125 = 1/12
    assert an.hertz_force(2, 2, 1, 1, 0, 0, 0.25) == pytest.approx(1 / 12)
    # nu = 0.5 on both: E* = 1/(0.75 + 0.75) = 2/3, F = 4/3 * 2/3 * 0.125 = 1/9
    assert an.hertz_force(2, 2, 1, 1, 0.5, 0.5, 0.25) == pytest.approx(1 / 9)


def test_neck_reference_by_hand():
    # R = 1, E = 1, nu = 0, lam = 1: a = 1; Eb = 1/pi, Lc = 1: column Lc/(Eb pi a^2) = 1/(1/pi * pi) = 1.
    # punch_factor 1 (issue 2's formula): each sphere (1 - 0)/(1 * 1) = 1, 1/K = 1 + 1 + 1 = 3.
    assert an.neck_stiffness(1, 1, 1, 1, 1 / PI, 1.0, 1.0, 0, 0, punch_factor=1.0) == pytest.approx(1 / 3)
    # default punch_factor 1/2 (rigid flat punch): 1/K = 0.5 + 0.5 + 1 = 2
    assert an.neck_stiffness(1, 1, 1, 1, 1 / PI, 1.0, 1.0, 0, 0) == pytest.approx(0.5)


def test_small_bond_limits():
    R, E, Eb = 7.5e-3, 60e9, 30e9
    unbonded = an.unbonded_stiffness(R, R, E, E)
    # lam = 0 exactly: the parallel bond is the bare spheres, the interface model and the neck carry nothing
    assert an.parallel_bond_stiffness(R, R, E, E, Eb, 0.0) == unbonded
    assert an.interface_stiffness(R, R, E, E, Eb, 0.0, 0.07 * R) == 0.0
    assert an.neck_stiffness(R, R, E, E, Eb, 0.0, 0.07 * R, 0.25, 0.25) == 0.0
    # and continuously: lam -> 0
    lam = np.array([1e-2, 1e-3, 1e-4])
    pc_excess = an.parallel_bond_stiffness(R, R, E, E, Eb, lam) / unbonded - 1
    pkn = an.interface_stiffness(R, R, E, E, Eb, lam, 0.07 * R) / unbonded
    assert np.all(np.diff(pc_excess) < 0) and pc_excess[-1] < 1e-7
    assert np.all(np.diff(pkn) < 0) and pkn[-1] < 1e-6


def test_thin_interface_limit_is_the_parallel_bond():
    R, E, Eb = 7.5e-3, 60e9, 12e9
    lam = np.linspace(0.0, 1.0, 11)
    pc = an.parallel_bond_stiffness(R, R, E, E, Eb, lam)
    # Lc = 0 exactly (kc = inf, Lb = 2R), including lam = 0 where kc = 0/0 would be undefined
    np.testing.assert_allclose(an.interface_stiffness(R, R, E, E, Eb, lam, 0.0), pc, rtol=1e-15)
    # and continuously: Lc -> 0 (lam > 0)
    gaps = np.array([1e-2, 1e-4, 1e-6]) * R
    err = [np.max(np.abs(an.interface_stiffness(R, R, E, E, Eb, lam[1:], g) / pc[1:] - 1)) for g in gaps]
    assert err[0] > err[1] > err[2] and err[2] < 1e-3


def test_monotone_in_bond_radius_and_bond_modulus():
    R, E, Lc = 7.5e-3, 60e9, 0.07 * 7.5e-3
    lam = np.linspace(0.01, 1.0, 50)[None, :]
    Eb = (E / np.array([5.0, 2.0, 1.0, 0.5, 0.2]))[:, None]  # stiffer bonds down the rows
    for K in (an.parallel_bond_stiffness(R, R, E, E, Eb, lam), an.interface_stiffness(R, R, E, E, Eb, lam, Lc),
              an.neck_stiffness(R, R, E, E, Eb, lam, Lc, 0.25, 0.25)):
        assert K.shape == (5, 50)
        assert np.all(np.diff(K, axis=1) > 0), "stiffness must grow with the bond radius"
        assert np.all(np.diff(K, axis=0) > 0), "stiffness must grow with the bond modulus"


def test_interface_model_never_exceeds_springs_without_the_layer():
    # With the layer compliance added, the series part is below the bare spheres' Kpn (Eq. 14 < Eq. 9)
    R, E = 1.0, 1.0
    K = an.interface_stiffness(R, R, E, E, 0.5, np.linspace(0.01, 1, 20), 0.07)
    bond = an.rod_stiffness(0.5, PI * np.linspace(0.01, 1, 20) ** 2, 2 - 0.07)
    assert np.all(K - bond < an.unbonded_stiffness(R, R, E, E))


def test_equal_sphere_forces_broadcast_and_cover_every_model():
    forces = an.equal_sphere_forces(particle_radius=7.5e-3, particle_modulus=60e9,
                                    modulus_ratio=np.array([[0.2], [5.0]]), bond_radius_ratio=np.linspace(0.1, 1, 4),
                                    gap_ratio=0.07, overlap_ratio=0.04, poisson=0.25)
    assert list(forces) == list(an.MODELS)
    assert all(f.shape == (2, 4) for f in forces.values())


@pytest.mark.parametrize("call, message", [
    (lambda: an.bond_radius(1.0, 1.0, 1.5), "lam must be <= 1"),
    (lambda: an.bond_radius(-1.0, 1.0, 0.5), "Ri must be > 0"),
    (lambda: an.particle_stiffness(np.nan, 1.0), "E must be > 0, got nan"),
    (lambda: an.interface_stiffness(1, 1, 1, 1, 1, 0.5, 2.0), "Lc must be < Ri + Rj"),
    (lambda: an.interface_stiffness(1, 1, 1, 1, 1, 0.5, -0.1), "Lc must be >= 0"),
    (lambda: an.force_quantities(1.0, h=0.0, Ep=1.0, Rp=1.0), "h must be > 0"),
])
def test_bad_inputs_raise_naming_the_argument(call, message):
    with pytest.raises(ValueError, match=message.replace("+", r"\+")):
        call()
