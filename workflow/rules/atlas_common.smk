# Helpers of workflow/rules/atlas.smk: the atlas grid of config atlas/ and its jobs (bondcontact.studies.atlas_grid,
# which imports neither xarray nor pandas: this file is read at every Snakemake start).
from pathlib import Path

from bondcontact.studies.atlas_grid import grid_from_config, jobs as atlas_grid_jobs

ATLAS_GRID = grid_from_config(config["atlas"])
ATLAS_JOBS = atlas_grid_jobs(ATLAS_GRID)


def atlas_job(wildcards):
    """The job's parameters (gap, Rj/Ri, every Poisson pair) for the key in its file name."""
    job = ATLAS_JOBS[wildcards.atlas_job]
    return {
        "gap_ratio": job.gap_ratio,
        "poisson_pairs": [list(pair) for pair in job.poisson_pairs],
        "radius_ratio": job.radius_ratio,
    }


def atlas_outputs():
    return [
        "results/datasets/stiffness_atlas.nc",
        "results/atlas/check_points.nc",
        "results/atlas/surrogates.json",
        "results/tables/atlas_closed_form.csv",
        "results/tables/atlas_evaluator.csv",
        "results/tables/atlas_cost.csv",
        "results/tables/atlas_cost_loads.csv",
        "results/tables/atlas_dem_codes.csv",
        "results/tables/atlas_dem_codes.md",
        *figure_files("atlas_kn"),
        *figure_files("atlas_errors"),
        *figure_files("atlas_dem"),
    ]


wildcard_constraints:
    atlas_job=r"gap[0-9.e+-]+_rr[0-9.]+",
