r"""Displacement fields on the meridian section (Fig. 11) and the interface-uniformity check.

The axisymmetric solution *is* the field on any meridian section of the 3D
body, so Fig. 11 (the paper's 3D plot of :math:`u_z` on the central section)
is drawn from it: sampled on a regular (r, z) grid of the modelled quarter of
the section (one half-sphere, half the bond) and mirrored at plot time
(:math:`u_z` is even in r and odd in z).

The paper's assumption (Eqs. 13-14, restated in Sect. 4.2), that the
interface layer deforms uniformly, is checked on the face ``z = Lc/2`` of the
layer ``|z| <= Lc/2, r <= Rb`` (the paper's Fig. 5, darkest grey) and on the
sphere-bond interface: for a uniformly compressed layer :math:`u_z` would be
the same at every r of the face.  The dataset records both profiles and
their spreads.

:func:`layer_rows` measures, on two meshes, the share of the overlap the
layer takes (FE against the series chain of the interface model, Eq. 14) and
the dishing of the sphere-bond interface.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..case import BondedPair
from ..fem.mesh2d import MeshSizes
from ..output.dataset import PAPER

if TYPE_CHECKING:  # the datasets' type only: the rules that write tables need not import xarray (0.4 s)
    import xarray as xr

__all__ = ["meridian_field", "interface_profile", "uniformity_table", "series_layer_share", "layer_face_uz",
           "layer_strain", "layer_metrics",
           "layer_rows", "layer_markdown", "write_layer_table"]


def _vertex_uz(basis, x):
    """u_r and u_z at the mesh's vertices (P2 nodal dofs)."""
    ur = x[basis.nodal_dofs[0]]
    uz = x[basis.nodal_dofs[1]]
    return ur, uz


def interface_profile(basis, x, mesh) -> tuple[np.ndarray, np.ndarray]:
    """``(r, u_z)`` at the vertices of the bond's face (the sphere-bond interface), sorted by r."""
    vertices = np.unique(mesh.facets[:, mesh.boundaries["interface"]])
    _, uz = _vertex_uz(basis, x)
    r = mesh.doflocs[0, vertices]
    order = np.argsort(r)
    return r[order], uz[vertices][order]


def meridian_field(case: BondedPair, mesh_scale: float = 0.5, n: int = 241, loaded_section: str = "free",
                   sizes: MeshSizes = MeshSizes()) -> xr.Dataset:
    """u_z (and u_r) on a regular (r, z) grid of the half model, NaN outside the body; the interface profile."""
    from matplotlib.tri import LinearTriInterpolator, Triangulation

    from ..fem.axisymmetric import solve_level  # here, not at import: the table and figure rules solve nothing

    level, basis, x = solve_level(case, mesh_scale, 2, loaded_section, sizes, return_fields=True)
    mesh = basis.mesh
    ur, uz = _vertex_uz(basis, x)
    nv = len(uz)  # vertices come first in the node numbering
    tri = Triangulation(mesh.doflocs[0, :nv], mesh.doflocs[1, :nv], mesh.t[:3].T)
    zc = case.Rp + 0.5 * case.Lc
    r = np.linspace(0.0, case.Rp, n)
    z = np.linspace(0.0, zc, n)
    R, Z = np.meshgrid(r, z, indexing="ij")
    uz_grid = np.ma.filled(LinearTriInterpolator(tri, uz)(R, Z), np.nan)
    ur_grid = np.ma.filled(LinearTriInterpolator(tri, ur)(R, Z), np.nan)
    r_face, uz_face = interface_profile(basis, x, mesh)
    spread = (uz_face.max() - uz_face.min()) / abs(uz_face.mean())
    # the paper's interface layer (Fig. 5, darkest): the slab |z| <= Lc/2, r <= Rb; its face z = Lc/2
    r_layer = np.linspace(0.0, case.Rb, 101)
    uz_layer = np.ma.filled(LinearTriInterpolator(tri, uz)(r_layer, np.full_like(r_layer, 0.5 * case.Lc)), np.nan)
    layer_spread = (np.nanmax(uz_layer) - np.nanmin(uz_layer)) / abs(np.nanmean(uz_layer))
    import xarray as xr

    ds = xr.Dataset(
        {
            "uz": (("r", "z"), uz_grid, {"long_name": "axial displacement u_z", "units": "m"}),
            "ur": (("r", "z"), ur_grid, {"long_name": "radial displacement u_r", "units": "m"}),
            "uz_interface": ("r_interface", uz_face,
                             {"long_name": "axial displacement u_z on the sphere-bond interface", "units": "m"}),
            "uz_layer_face": ("r_layer", uz_layer,
                              {"long_name": "axial displacement u_z on the interface layer's face z = Lc/2",
                               "units": "m"}),
        },
        coords={
            "r": ("r", r, {"long_name": "radial coordinate r", "units": "m"}),
            "z": ("z", z, {"long_name": "axial coordinate z from the gap's mid-plane", "units": "m"}),
            "r_interface": ("r_interface", r_face, {"long_name": "radius of the interface vertex", "units": "m"}),
            "r_layer": ("r_layer", r_layer, {"long_name": "radius on the interface layer's face", "units": "m"}),
        },
        attrs={
            "title": f"Axial displacement on the meridian section of two bonded spheres, Rb/Rp = {case.bond_radius_ratio:g} "
                     "(Fig. 11)",
            "references": PAPER,
            "bond_radius_ratio": case.bond_radius_ratio, "modulus_ratio": case.modulus_ratio,
            "gap_ratio": case.gap_ratio, "overlap_ratio": case.overlap_ratio, "particle_radius": case.Rp,
            "loaded_section_displacement_m": case.u, "mesh_scale": mesh_scale, "ndofs": level.ndofs,
            "normal_force_N": level.value,
            "interface_uz_spread": float(spread),
            "interface_uz_spread_comment": ("(max - min)/|mean| of u_z over the sphere-bond interface, r in [0, Rb]"),
            "layer_uz_spread": float(layer_spread),
            "layer_uz_spread_comment": ("(max - min)/|mean| of u_z over the face z = Lc/2 of the interface layer "
                                        "(|z| <= Lc/2, r <= Rb; the paper's Fig. 5, darkest); 0 for the uniformly "
                                        "compressed layer of the paper's assumption (Eqs. 13-14)"),
        },
    )
    return ds


def uniformity_table(fields) -> str:
    """CSV: per field dataset, how far u_z on the layer face and on the interface is from uniform."""
    lines = ["bond_radius_ratio,modulus_ratio,layer_face_uz_spread,interface_uz_spread,"
             "layer_face_uz_over_u_axis,layer_face_uz_over_u_edge"]
    for ds in fields:
        u = ds.attrs["loaded_section_displacement_m"]
        face = ds["uz_layer_face"].values / u
        lines.append(f"{ds.attrs['bond_radius_ratio']:g},{ds.attrs['modulus_ratio']:g},"
                     f"{ds.attrs['layer_uz_spread']:.6g},{ds.attrs['interface_uz_spread']:.6g},"
                     f"{face[0]:.6g},{face[-1]:.6g}")
    return "\n".join(lines) + "\n"


def series_layer_share(case: BondedPair, alpha: float = 4.0) -> float:
    """The share of the overlap the interface layer takes in the interface model's series chain (Eqs. 13-14).

    The chain sphere - layer - sphere carries one force, so each spring takes
    the share of the overlap its compliance has: ``(1/kc) / (1/ki + 1/kj + 1/kc)``
    with ``k = alpha E R`` (Eq. 10) and ``kc = Eb Ab / Lc`` (Eq. 13).
    """
    from ..analytical import particle_stiffness, rod_compliance

    c_layer = float(rod_compliance(case.Eb, np.pi * case.Rb**2, case.Lc))
    c_sphere = 1.0 / float(particle_stiffness(case.Ep, case.Rp, alpha))
    return c_layer / (2.0 * c_sphere + c_layer)


def _probes(basis, points):
    """The matrix that evaluates a solution of ``basis`` at ``points`` (2, n), for a curved P2 mesh.

    scikit-fem's ``probes`` needs an element finder, which its curved
    triangles lack; the straight-sided triangles of the same vertices find the
    element (near an arc edge possibly its neighbour, which then evaluates its
    polynomial just outside itself), and the isoparametric map is inverted by
    Newton's method in that element.  Row ``c * n + i`` is component c at point i.
    """
    from scipy.sparse import coo_matrix
    from skfem import MeshTri1

    mesh, n = basis.mesh, points.shape[1]
    cells = MeshTri1(mesh.p, mesh.t, sort_t=False).element_finder()(*points)
    local = basis.mapping.invF(points[:, :, None], tind=cells)
    values = np.array([basis.elem.gbasis(basis.mapping, local, k, tind=cells)[0] for k in range(basis.Nbfun)])
    ncomp = values.shape[1]  # (Nbfun, components, n, 1)
    rows = np.tile(np.arange(ncomp * n), basis.Nbfun)
    cols = basis.element_dofs[:, np.tile(cells, ncomp)].ravel()
    return coo_matrix((values.ravel(), (rows, cols)), shape=(ncomp * n, basis.N)).tocsr()


def layer_face_uz(basis, x, case: BondedPair, n: int = 201) -> tuple[np.ndarray, np.ndarray]:
    """``(r, u_z)`` on the interface layer's face z = Lc/2, r in [0, Rb] (``n`` points), from the P2 solution."""
    # points just inside the face (the axis and the bond's lateral surface are boundaries of the mesh)
    r = case.Rb * np.linspace(1e-6, 1.0 - 1e-6, n)
    return r, (_probes(basis, np.vstack([r, np.full(n, 0.5 * case.Lc)])) @ x)[n:]


def layer_strain(basis, x, case: BondedPair, n: int = 201) -> float:
    """Mean axial compressive strain of the interface layer |z| <= Lc/2, r <= Rb: -u_z(Lc/2) / (Lc/2), face average."""
    r, uz = layer_face_uz(basis, x, case, n)
    return float(np.trapezoid(-uz * r, r) / np.trapezoid(r, r) / (0.5 * case.Lc))


def layer_metrics(case: BondedPair, mesh_scale: float, n: int = 201, loaded_section: str = "free",
                  sizes: MeshSizes = MeshSizes()) -> dict:
    """How much of the overlap the layer takes, and how the interface dishes, on one mesh.

    ``layer_share_*``: the layer |z| <= Lc/2, r <= Rb (the paper's Fig. 5,
    darkest) is compressed by ``2 |u_z(r, Lc/2)|`` of the overlap ``h = 2 u``,
    so its share at radius r is ``-u_z(r, Lc/2) / u``: on the axis, at the
    bond's edge and averaged over the face (weight 2 pi r).
    ``interface_dish_over_u``: u_z on the sphere-bond interface, axis minus
    bond edge, over u (0 for an interface that moves as a rigid plane).
    """
    from ..fem.axisymmetric import solve_level  # here, not at import: the table and figure rules solve nothing

    level, basis, x = solve_level(case, mesh_scale, 2, loaded_section, sizes, return_fields=True)
    r, uz = layer_face_uz(basis, x, case, n)
    share = -uz / case.u
    r_face, uz_face = interface_profile(basis, x, basis.mesh)
    return {
        "bond_radius_ratio": case.bond_radius_ratio, "modulus_ratio": case.modulus_ratio,
        "mesh_scale": float(mesh_scale), "ndofs": level.ndofs,
        "layer_share_axis": float(share[0]), "layer_share_edge": float(share[-1]),
        "layer_share_mean": float(np.trapezoid(share * r, r) / np.trapezoid(r, r)),
        "interface_dish_over_u": float((uz_face[0] - uz_face[-1]) / case.u),
        "interface_uz_spread": float((uz_face.max() - uz_face.min()) / abs(uz_face.mean())),
    }


def layer_rows(cases, mesh_scales, alpha: float = 4.0, log=None) -> list[dict]:
    """:func:`layer_metrics` of every case on every mesh, with the series chain's share beside it."""
    rows = []
    for case in cases:
        for s in mesh_scales:
            row = layer_metrics(case, s)
            row["series_model_layer_share"] = series_layer_share(case, alpha)
            rows.append(row)
            if log is not None:
                print(row, file=log, flush=True)
    return rows


def layer_markdown(rows: list[dict]) -> str:
    """The layer table, and how much the finer mesh changed each number."""
    cols = list(rows[0])
    scales = sorted({r["mesh_scale"] for r in rows}, reverse=True)
    measured = ("layer_share_axis", "layer_share_edge", "layer_share_mean", "interface_dish_over_u")
    change = max(abs(a[k] - b[k]) for a in rows for b in rows if a["bond_radius_ratio"] == b["bond_radius_ratio"]
                 and a["mesh_scale"] == scales[0] and b["mesh_scale"] == scales[-1] for k in measured)
    fe = [r for r in rows if r["bond_radius_ratio"] == min(x["bond_radius_ratio"] for x in rows)]
    lines = [
        f"# The interface layer's share of the overlap, and the dishing of the interface (Fig. 11, "
        f"Ep/Eb = {rows[0]['modulus_ratio']:g})",
        "",
        "Layer share = compression of the layer |z| <= Lc/2, r <= Rb over the overlap h (FE, on the layer's face "
        "z = Lc/2: on the axis, at the bond's edge, face average); the interface model's series chain (Eq. 14) gives "
        "it the share `series_model_layer_share`. Dish = u_z on the sphere-bond interface, axis minus bond edge, over "
        f"u. Meshes: mesh_scale {' and '.join(f'{s:g}' for s in scales)}; the finer mesh changes these numbers by at "
        f"most {change:.2g}.",
        "",
        f"At Rb/Rp = {fe[0]['bond_radius_ratio']:g} the layer takes {100 * min(r['layer_share_axis'] for r in fe):.0f}–"
        f"{100 * max(r['layer_share_edge'] for r in fe):.0f} % of the overlap in FE, "
        f"{100 * fe[0]['series_model_layer_share']:.0f} % in the series chain.",
        "",
        "| " + " | ".join(cols) + " |",
        "|" + "|".join("---" for _ in cols) + "|",
    ]
    for r in rows:
        lines.append("| " + " | ".join(f"{v:.4g}" if isinstance(v, float) else str(v) for v in r.values()) + " |")
    return "\n".join(lines) + "\n"


def write_layer_table(rows: list[dict], csv_path, md_path) -> None:
    import pandas as pd

    from ..output.dataset import write_text

    write_text(pd.DataFrame(rows).to_csv(index=False, float_format="%.10g", lineterminator="\n"), csv_path)
    write_text(layer_markdown(rows), md_path)
