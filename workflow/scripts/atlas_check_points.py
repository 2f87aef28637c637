"""Glue for rule atlas_check_points: FE stiffness at config atlas/check_points points drawn off the grid, and
atlas/check_points_near_equator more next to the equator."""
import sys

sys.stderr = open(snakemake.log[0], "w")

from bondcontact.output.dataset import write_netcdf
from bondcontact.output.provenance import attach_provenance
from bondcontact.studies.atlas import SCALE, grid_from_config, solve_points
from bondcontact.studies.atlas_strata import stratified_points, with_strata

a = snakemake.params.atlas
grid = grid_from_config(a)
points, strata = stratified_points(grid, a["check_points"], a["check_points_near_equator"], a["check_seed"])
ds = with_strata(solve_points(points, grid, log=sys.stderr), strata, a["check_points_near_equator"])
attach_provenance(ds, config={"atlas": a, "scale": SCALE},
                  command=f"snakemake rule {snakemake.rule} (workflow/scripts/atlas_check_points.py)")
write_netcdf(ds, snakemake.output.points)
