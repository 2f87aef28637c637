"""The thin bond's structured layer (MeshSizes.layer_split, mesh2d.layer_columns): where it is, what it is, and
that it changes no answer beyond the estimates.

Its elements are columns across the layer, elongated along r, instead of triangles the size of the local
half-thickness; the forces on a thin gap must be those of the isotropic layer (``MeshSizes(layer_columns=False)``,
the previous meshes) within the two estimates, and a tight reference must side with the structured one where the
two differ.
"""

from __future__ import annotations

import numpy as np
import pytest

from bondcontact.case import BondedPair
from bondcontact.fem import axisymmetric, fourier, fourier_pair
from bondcontact.fem.mesh2d import column_edges, layer_columns, mesh_half_model
from bondcontact.fem.mesh2d_pair import mesh_pair_model, pair_split
from bondcontact.fem.sizing import Geometry, MeshSizes, evaluate

ISOTROPIC = MeshSizes(layer_columns=False)


@pytest.mark.parametrize("lam, gap, split", [
    (0.3, 0.001, True), (0.05, 0.001, True), (1.0, 0.001, True), (0.3, 0.0173, True),
    (0.2, 0.07, False), (0.6, 0.07, False), (0.3, 0.3, False),  # the paper's gap and a wide one: as before
])
def test_the_layer_is_split_only_where_it_is_thin_and_short_of_its_edge(lam, gap, split):
    sizes, geo = MeshSizes(), Geometry(lam, gap)
    r1 = sizes.layer_split(geo)
    assert (r1 > 0.0) == split
    assert ISOTROPIC.layer_split(geo) == 0.0
    if split:
        r = np.linspace(0.0, r1, 200)
        t = sizes.thickness(geo, r)
        # thin: every column at least layer_aspect times the isotropic size across the layer
        assert np.all(sizes.column_width(geo, r) >= sizes.layer_aspect * t / sizes.across_layer * (1 - 1e-3))
        # short of the edge by edge_zone local thicknesses (the cusp of lambda = 1 has no edge zone to keep)
        rr = np.linspace(r1, lam, 2001)
        assert np.trapezoid(1.0 / sizes.thickness(geo, rr), rr) >= sizes.edge_zone * (1 - 1e-3)


def test_the_columns_are_where_gmsh_puts_the_interface_nodes():
    """column_edges integrates the law as gmsh does: gmsh's own 1D mesh of the same arc has as many nodes, give or
    take one (measured: equal here, and at Rb/Rp 1, s 0.25; one more at Rb/Rp 0.05, s 1), at nearly the same places
    (here 0.08 of the narrowest column apart; gmsh steps along the arc's parameter, the columns along r)."""
    from bondcontact.fem.mesh2d import LC_INTEGRATION_PRECISION
    from bondcontact.fem.mesher import gmsh_session
    from bondcontact.fem.sizing import set_background

    sizes, geo, s = MeshSizes(), Geometry(0.3, 0.001), 0.5
    r_k, rows = layer_columns(sizes, geo, s)
    assert rows == 4 and r_k[0] == 0.0 and np.all(np.diff(r_k) > 0)
    law = sizes.expression(geo, s, layer_split=r_k[-1])
    z1 = geo.zc - np.sqrt(1 - r_k[-1] ** 2)
    with gmsh_session("columns") as g:
        D, C1, O = (g.model.geo.addPoint(*p, 0.0) for p in ((0.0, 0.5 * geo.gap), (r_k[-1], z1), (0.0, geo.zc)))
        arc = g.model.geo.addCircleArc(D, O, C1)
        g.model.geo.synchronize()
        set_background(g, law)
        g.option.setNumber("Mesh.LcIntegrationPrecision", LC_INTEGRATION_PRECISION)
        g.model.mesh.generate(1)
        nodes = g.model.mesh.getNodes(1, arc, includeBoundary=True)[1].reshape(-1, 3)
    assert abs(len(nodes) - len(r_k)) <= 1
    # and where: gmsh's nodes and the columns' edges at the same fractions of the count
    gm = np.sort(nodes[:, 0])
    assert len(gm) == len(r_k) and np.max(np.abs(gm - r_k)) < 0.25 * np.min(np.diff(r_k))


def test_evaluate_reads_the_formulas_operators():
    assert evaluate("Min(x, y) + Max(x, y)^2 + Sqrt(4.0)*Step(x - 0.5) + Abs(-1.0)", 0.25, 2.0) == pytest.approx(
        0.25 + 4.0 + 0.0 + 1.0)
    assert float(evaluate("Step(x - 0.5)", 0.75, 0.0)) == 1.0
    law = MeshSizes().expression(Geometry(0.3, 0.07), 1.0)
    assert float(evaluate(law, 0.9, 1.0)) == pytest.approx(0.25)  # far from the bond: `far`


def test_the_structured_part_is_columns_of_rows_and_the_mesh_is_valid():
    case = BondedPair(bond_radius_ratio=0.3, modulus_ratio=1.0, gap_ratio=0.001)
    sizes, s = MeshSizes(), 1.0
    r_k, rows = layer_columns(sizes, Geometry(0.3, 0.001), s)
    am = mesh_half_model(case, s, sizes=sizes)
    assert am.min_scaled_jacobian > 0.0
    m = am.mesh
    Rp = case.particle_radius
    bond = m.subdomains["bond"]
    centroid_r = m.p[0, m.t[:, bond]].mean(axis=0) / Rp
    inner = bond[centroid_r < r_k[-1]]
    assert len(inner) == 2 * (len(r_k) - 1) * rows
    # every vertex of the structured part is on a column's edge
    r_vertices = np.unique(m.p[0, m.t[:, inner]] / Rp)
    assert np.allclose(r_vertices, r_k[np.argmin(np.abs(r_vertices[:, None] - r_k[None, :]), axis=1)], atol=1e-12)
    # far fewer elements in the bond than the isotropic layer's (9.9x fewer at this scale, measured)
    iso = mesh_half_model(case, s, sizes=ISOTROPIC).mesh
    assert len(bond) < 0.25 * len(iso.subdomains["bond"])


@pytest.mark.parametrize("lam, ep, load", [(0.05, 0.01, "normal"), (0.3, 1.0, "bending"), (0.3, 100.0, "torsion")])
def test_thin_gaps_keep_the_isotropic_layers_forces_within_the_estimates(lam, ep, load):
    case = BondedPair(bond_radius_ratio=lam, modulus_ratio=ep, gap_ratio=0.001)

    def run(sizes):
        if load == "normal":
            return axisymmetric.solve(case, rtol=1e-3, sizes=sizes)
        return fourier.solve(case, load, rtol=1e-3, sizes=sizes)

    new, old = run(MeshSizes()), run(ISOTROPIC)
    diff = abs(new.stiffness_normalised / old.stiffness_normalised - 1.0)
    assert diff <= new.estimated_rel_error + old.estimated_rel_error
    assert new.ndofs < 0.5 * old.ndofs


@pytest.mark.parametrize("gap, reference", [(0.001, 1.9295351704), (0.0173, 1.9285052567)])
def test_a_tight_reference_sides_with_the_structured_layer(gap, reference):
    """Rb/Rp 1, Ep/Eb 0.01, torsion, where the two meshes' rtol-1e-3 answers differ most (1.4 and 3.6 of their
    summed estimates on benchmarks/bench_grading.py --compare layer's panel).

    Each reference (Ep Rp^3) is both families' rtol 2e-6 / 3e-6 answer (Lc/Rp 0.001: 96k dofs structured, 1.16M
    isotropic, agreeing to 7e-10; Lc/Rp 0.0173: 81k and 271k, to 3e-9; measured for this test). The structured
    layer's answer is within its estimate of it; the isotropic layer's was not (1.929859 and 1.928781: 1.7e-4 and
    1.4e-4 off, under estimates of 1.1e-4 and 3.0e-5).
    """
    case = BondedPair(bond_radius_ratio=1.0, modulus_ratio=0.01, gap_ratio=gap)
    r = fourier.solve(case, "torsion", rtol=1e-3)
    assert abs(r.stiffness_normalised / reference - 1.0) <= r.estimated_rel_error


def test_the_full_pair_is_split_where_both_spheres_call_the_layer_thin():
    case = BondedPair(bond_radius_ratio=0.3, modulus_ratio=1.0, gap_ratio=0.001, partner_radius_ratio=2.0)
    sizes = MeshSizes()
    r1 = pair_split(case, sizes)
    assert r1 == pytest.approx(min(sizes.layer_split(Geometry(0.3, 0.001)),
                                   2.0 * sizes.layer_split(Geometry(0.15, 0.0005))))
    assert pair_split(case, ISOTROPIC) == 0.0
    am, iso = mesh_pair_model(case, 1.0, sizes=sizes), mesh_pair_model(case, 1.0, sizes=ISOTROPIC)
    assert am.min_scaled_jacobian > 0.0
    assert len(am.mesh.subdomains["bond"]) < 0.25 * len(iso.mesh.subdomains["bond"])
    new = fourier_pair.solve(case, "torsion", rtol=1e-3)
    old = fourier_pair.solve(case, "torsion", rtol=1e-3, sizes=ISOTROPIC)
    assert abs(new.stiffness_normalised / old.stiffness_normalised - 1.0) <= (
        new.estimated_rel_error + old.estimated_rel_error)


def test_column_edges_equidistribute_the_least_size():
    r_k = column_edges(1.0, [("0.1 + 0.0*y", lambda r: 0.0 * r), ("0.2 + 0.0*y", lambda r: 0.0 * r)])
    assert len(r_k) == 11 and np.allclose(np.diff(r_k), 0.1)
