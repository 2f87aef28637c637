"""Glue for rule fig_stiffness: the stiffness dataset -> each load's stiffness against Rb/Rp, with the DEM formulas."""
import sys

sys.stderr = open(snakemake.log[0], "w")

from pathlib import Path

import xarray as xr

from bondcontact.output.plotting import save, stiffness_figure

with xr.open_dataset(snakemake.input.dataset) as ds:
    for load in snakemake.params.loads:
        paths = [path for path in snakemake.output if Path(path).stem == f"stiffness_{load}"]
        save(stiffness_figure(ds, load), paths, dpi=snakemake.params.dpi)
