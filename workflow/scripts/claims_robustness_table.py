"""Glue for rule claims_robustness_table: the robustness dataset -> the table of the closest readings (CSV, Markdown)."""
import sys

sys.stderr = open(snakemake.log[0], "w")

import xarray as xr

from bondcontact.studies.claims_robustness import write_robustness

with xr.open_dataset(snakemake.input.dataset) as ds:
    write_robustness(ds, snakemake.output.csv, snakemake.output.md, tolerance_pp=snakemake.params.tolerance_pp)
