"""Glue for rule atlas_batch: one gap and Rj/Ri; every Rb/Rp, Ep/Eb and Poisson pair of the grid -> netCDF."""
import sys

sys.stderr = open(snakemake.log[0], "w")

from bondcontact.output.dataset import write_netcdf
from bondcontact.output.provenance import attach_provenance
from bondcontact.studies.atlas import SCALE, Job, grid_from_config, solve_job

p = snakemake.params
job = Job(**p.job)
grid = grid_from_config({"rtol": p.rtol, "loads": p.loads, "bond_radius_ratios": p.bond_radius_ratios,
                         "modulus_ratios": p.modulus_ratios, "gap_ratios": [job.gap_ratio], "poisson": [],
                         "poisson_pairs": [list(pair) for pair in job.poisson_pairs],
                         "radius_ratios": [job.radius_ratio]})
ds = solve_job(job, grid, log=sys.stderr)
attach_provenance(ds, config={"scale": SCALE, "rtol": p.rtol, "loads": p.loads,
                              "bond_radius_ratios": p.bond_radius_ratios, "modulus_ratios": p.modulus_ratios,
                              "job": p.job},
                  command=f"snakemake rule {snakemake.rule} (workflow/scripts/atlas_batch.py)")
write_netcdf(ds, snakemake.output.batch)
