"""Where each of :data:`bondcontact.case.PARAMETERS` appears in the workflow config.

``workflow/schemas/config.schema.yaml`` checks types, required keys and ranges
before any job runs; JSON Schema cannot say "finite", so :func:`check_values`
then rejects NaN and infinities (and re-checks every range against
``PARAMETERS``, so a drifted schema cannot let a bad value through).
``tests/test_config.py`` checks that the schema's ranges equal ``PARAMETERS``
at every path listed in :data:`CONFIG_PARAMETERS`.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping

from .case import ParameterError, check

__all__ = ["CONFIG_PARAMETERS", "lookup", "check_values"]

#: config path (keys joined by "/", "*" for every item of a list) -> name in PARAMETERS.
CONFIG_PARAMETERS: dict[str, str] = {
    "case/particle_radius": "particle_radius",
    "case/particle_modulus": "particle_modulus",
    "case/poisson": "poisson",
    "case/poisson_bond": "poisson_bond",
    "case/gap_ratio": "gap_ratio",
    "case/overlap_ratio": "overlap_ratio",
    "analytical/alpha": "alpha",
    "analytical/modulus_ratios/*": "modulus_ratio",
    "analytical/bond_radius_ratio_grid/start": "bond_radius_ratio",
    "analytical/bond_radius_ratio_grid/stop": "bond_radius_ratio",
    "fe/bond_radius_ratios/*": "bond_radius_ratio",
    "fe/modulus_ratios/*": "modulus_ratio",
    "fe/rtol": "rtol",
    "claims/tolerance_pp": "tolerance_pp",
    "fe/overlap_ratios_curve/*": "overlap_ratio",
    "claims/modulus_ratios/*": "modulus_ratio",
    "claims/robustness/modulus_ratio": "modulus_ratio",
    "claims/robustness/gap_ratios/*": "gap_ratio",
    "claims/robustness/poissons/*": "poisson",
    "fields/bond_radius_ratios/*": "bond_radius_ratio",
    "fields/modulus_ratio": "modulus_ratio",
    "fields/mesh_scale": "mesh_scale",
    "fields/refined_mesh_scale": "mesh_scale",
    "accuracy/cases/*/bond_radius_ratio": "bond_radius_ratio",
    "accuracy/cases/*/modulus_ratio": "modulus_ratio",
    "accuracy/reference_scales/*": "mesh_scale",
    "accuracy/axisymmetric_p1_scales/*": "mesh_scale",
    "accuracy/axisymmetric_p2_scales/*": "mesh_scale",
    "accuracy/solid3d_p1_scales/*": "mesh_scale",
    "accuracy/solid3d_p2_scales/*": "mesh_scale",
    "nonlinear/bond_radius_ratio": "bond_radius_ratio",
    "nonlinear/modulus_ratios/*": "modulus_ratio",
    "nonlinear/overlap_ratios/*": "overlap_ratio",
    "nonlinear/mesh_scales/*": "mesh_scale",
    "nonlinear/fillet_ratios/*": "fillet_ratio",
    "nonlinear/radius_study/fillet_ratios/*": "fillet_ratio",
    "nonlinear/rtol_difference": "rtol_difference",
    "nonlinear/table_overlap_ratio": "overlap_ratio",
    "unequal/partner_radius_ratios/*": "partner_radius_ratio",
    "unequal/partner_modulus_ratios/*": "partner_modulus_ratio",
    "unequal/bond_radius_ratios/*": "bond_radius_ratio",
    "unequal/modulus_ratio": "modulus_ratio",
    "stiffness/bond_radius_ratios/*": "bond_radius_ratio",
    "stiffness/modulus_ratios/*": "modulus_ratio",
    "stiffness/rtol": "rtol",
    "stiffness/table_bond_radius_ratios/*": "bond_radius_ratio",
    "stiffness/crosscheck_3d/modulus_ratio": "modulus_ratio",
    "stiffness/crosscheck_3d/cases/*/bond_radius_ratio": "bond_radius_ratio",
    "stiffness/crosscheck_3d/cases/*/mesh_scale": "mesh_scale_3d",
    "atlas/rtol": "rtol",
    "atlas/bond_radius_ratios/*": "bond_radius_ratio",
    "atlas/check_points_near_equator/from_bond_radius_ratio": "bond_radius_ratio",
    "atlas/modulus_ratios/*": "modulus_ratio",
    "atlas/gap_ratios/*": "gap_ratio",
    "atlas/poisson/*": "poisson",
    "atlas/poisson_pairs/*/*": "poisson",
    "atlas/radius_ratios/*": "radius_ratio",
}


def lookup(config: Mapping, path: str) -> Iterator[tuple[str, object]]:
    """Yield ``(where, value)`` for every value at ``path`` ("*" expands a list); nothing if absent."""
    nodes: list[tuple[str, object]] = [("", config)]
    for key in path.split("/"):
        expanded = []
        for where, node in nodes:
            if key == "*" and isinstance(node, list):
                expanded += [(f"{where}[{i}]", item) for i, item in enumerate(node)]
            elif isinstance(node, Mapping) and key in node:
                expanded.append((f"{where}/{key}" if where else key, node[key]))
        nodes = expanded
    yield from nodes


def check_values(config: Mapping) -> None:
    """Raise :class:`~bondcontact.case.ParameterError` naming the first non-finite or out-of-range value."""
    for path, name in CONFIG_PARAMETERS.items():
        for where, value in lookup(config, path):
            try:
                check(name, value)
            except ParameterError as exc:
                raise ParameterError(f"config field {where}: {exc}") from None
    _check_fe_geometry(config)
    stiffness = config.get("stiffness", {})
    missing = [x for x in stiffness.get("table_bond_radius_ratios", []) if x not in stiffness.get("bond_radius_ratios", [])]
    if missing:
        raise ParameterError(f"config field stiffness/table_bond_radius_ratios: {missing} are not in "
                             f"stiffness/bond_radius_ratios {stiffness.get('bond_radius_ratios')}")
    _check_claims(config)
    _check_fillets(config)
    grid = config.get("analytical", {}).get("bond_radius_ratio_grid", {})
    if "start" in grid and "stop" in grid and not grid["start"] < grid["stop"]:
        raise ParameterError(
            f"config field analytical/bond_radius_ratio_grid: start ({grid['start']!r}) must be below stop "
            f"({grid['stop']!r})"
        )


#: config paths of the Rb/Rp values that finite-element jobs mesh
FE_BOND_RADIUS_PATHS = ("fe/bond_radius_ratios/*", "fields/bond_radius_ratios/*", "accuracy/cases/*/bond_radius_ratio",
                        "nonlinear/bond_radius_ratio", "unequal/bond_radius_ratios/*", "stiffness/bond_radius_ratios/*",
                        "stiffness/crosscheck_3d/cases/*/bond_radius_ratio", "atlas/bond_radius_ratios/*")


def _check_fe_geometry(config: Mapping) -> None:
    """The FE meshes' own limits (tighter than the analytical ranges), checked before any job starts."""
    from .fem.mesh2d import MIN_BOND_RADIUS_RATIO, MIN_GAP_RATIO

    for where, gap in [*lookup(config, "case/gap_ratio"), *lookup(config, "claims/robustness/gap_ratios/*"),
                       *lookup(config, "atlas/gap_ratios/*")]:
        if isinstance(gap, (int, float)) and gap < MIN_GAP_RATIO:
            raise ParameterError(f"config field {where} = {gap:g}: the finite-element jobs need Lc/Rp >= "
                                 f"{MIN_GAP_RATIO:g} (at Lc = 0 the spheres touch at a point)")
    for path in FE_BOND_RADIUS_PATHS:
        for where, value in lookup(config, path):
            if isinstance(value, (int, float)) and value < MIN_BOND_RADIUS_RATIO:
                raise ParameterError(f"config field {where} = {value:g}: the finite-element meshes need "
                                     f"Rb/Rp >= {MIN_BOND_RADIUS_RATIO:g}")
    _check_unequal_geometry(config)


def _check_claims(config: Mapping) -> None:
    """The claim check reads the FE sweep: its Ep/Eb must be among fe/modulus_ratios."""
    swept = config.get("fe", {}).get("modulus_ratios")
    if not isinstance(swept, list):
        return
    for where, value in lookup(config, "claims/modulus_ratios/*"):
        if value not in swept:
            raise ParameterError(f"config field {where} = {value!r}: the claim check reads the FE sweep, so it must "
                                 f"be one of fe/modulus_ratios {swept}")


def _check_fillets(config: Mapping) -> None:
    """Every fillet radius of config nonlinear/fillet_ratios must fit in the half bond of the Fig. 9 case."""
    from .case import BondedPair
    from .fem.mesh2d import fillet_points

    nonlinear, case = config.get("nonlinear", {}), config.get("case", {})
    lam, gap = nonlinear.get("bond_radius_ratio"), case.get("gap_ratio")
    if not all(isinstance(v, (int, float)) for v in (lam, gap)):
        return
    for where, rho in [*lookup(config, "nonlinear/fillet_ratios/*"),
                       *lookup(config, "nonlinear/radius_study/fillet_ratios/*")]:
        if isinstance(rho, (int, float)) and rho > 0:
            try:
                fillet_points(BondedPair(bond_radius_ratio=lam, modulus_ratio=1.0, gap_ratio=gap), rho)
            except ParameterError as exc:
                raise ParameterError(f"config field {where}: {exc}") from None


def _check_unequal_geometry(config: Mapping) -> None:
    """Every pair of config unequal/ within the full-pair meshes' limits (mesh2d_pair.check_pair_geometry)."""
    from .case import BondedPair
    from .fem.mesh2d_pair import check_pair_geometry

    gap = config.get("case", {}).get("gap_ratio")
    ratio = config.get("unequal", {}).get("modulus_ratio")
    if not all(isinstance(x, (int, float)) for x in (gap, ratio)):
        return
    for where_rho, rho in lookup(config, "unequal/partner_radius_ratios/*"):
        for where_lam, lam in lookup(config, "unequal/bond_radius_ratios/*"):
            try:
                check_pair_geometry(BondedPair(lam, ratio, gap_ratio=gap, partner_radius_ratio=rho))
            except ParameterError as exc:
                raise ParameterError(f"config fields {where_rho} = {rho:g}, {where_lam} = {lam:g}: {exc}") from None
