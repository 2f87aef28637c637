"""Check points in two strata: uniform over the atlas's box, and extra ones next to the equator.

The check points of :func:`bondcontact.studies.atlas.check_points` are uniform in the evaluator's coordinates, so
that each cell gets points in proportion to its width; their largest error is what ``method='atlas'`` reports.
Next to the equator (Rb/Rp 0.98-1, the last four cells of the packaged grids), where a stiff bond reaching it
changes the stiffness steeply, the errors were larger than the box's: on the lateral atlas's 100 points torsion's
largest was 0.17 %, on three samples of 30 FE points drawn in Rb/Rp 0.98-1 0.19-0.53 % (docs/atlas.md).  So a grid
may draw more points there (config ``atlas/check_points_near_equator``: the same rule, the Rb/Rp draw limited to
``[from, max]``, an independent stream of the same seed), and a bond there is given their largest error with the
uniform points' there (``studies.atlas_fit.evaluator_errors``, ``surrogate.api``).  The uniform stratum stays
what it was: its points are those of earlier runs.
"""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING

import numpy as np
import xarray as xr

if TYPE_CHECKING:
    from .atlas_grid import AtlasGrid

__all__ = ["FROM_ATTR", "STRATA", "near_equator", "stratified_points", "uniform_only", "with_strata"]

#: the strata's names, in the order their points come
STRATA = ("uniform", "near_equator")


def stratified_points(grid: AtlasGrid, n: int, near: dict, seed: int) -> tuple[list[dict], list[str]]:
    """``(points, strata)``: :func:`~.atlas.check_points` ``(grid, n, seed)``, then ``near["points"]`` drawn by the
    same rule with Rb/Rp in ``[near["from_bond_radius_ratio"], max]`` (seed ``[seed, 1]``), and each point's
    stratum."""
    from .atlas import check_points  # the FE side: only the rule that draws the points needs it

    points = check_points(grid, n, seed)
    strata = [STRATA[0]] * len(points)
    lo = float(near["from_bond_radius_ratio"])
    if near["points"] and lo < grid.bond_radius_ratios[-1]:
        nodes = tuple(sorted({lo, *(x for x in grid.bond_radius_ratios if x > lo)}))
        extra = check_points(dataclasses.replace(grid, bond_radius_ratios=nodes), near["points"], [seed, 1])
        points, strata = points + extra, strata + [STRATA[1]] * len(extra)
    return points, strata


#: the check points' attribute holding where the near-equator stratum begins
FROM_ATTR = "near_equator_from_bond_radius_ratio"


def with_strata(ds: xr.Dataset, strata: list[str], near: dict) -> xr.Dataset:
    """The check points' dataset with each point's stratum as a coordinate and where the near-equator stratum
    begins as an attribute (:data:`FROM_ATTR`), if it has points."""
    out = ds.assign_coords(stratum=("point", np.array(strata, dtype=str)))
    out.stratum.attrs = {"long_name": "stratum of the check point's draw: uniform over the box, or extra next to "
                                      "the equator (config atlas/check_points_near_equator)"}
    if STRATA[1] in strata:
        out.attrs[FROM_ATTR] = float(near["from_bond_radius_ratio"])
    return out


def uniform_only(check: xr.Dataset) -> xr.Dataset:
    """The uniform stratum of a check-point dataset (all of it if it has no strata: an earlier run's)."""
    if "stratum" not in check.coords:
        return check
    return check.isel(point=np.flatnonzero(check.stratum.values == STRATA[0]))


def near_equator(check: xr.Dataset, lo: float) -> xr.Dataset:
    """The check points of every stratum with Rb/Rp >= ``lo``."""
    return check.isel(point=np.flatnonzero(check.bond_radius_ratio.values >= lo))
