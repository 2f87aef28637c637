"""Glue for rule fig9: the finite-strain dataset -> Fig. 9 and its convergence figure."""
import sys

sys.stderr = open(snakemake.log[0], "w")

import xarray as xr

from bondcontact.output.fig9_plots import fig9, fig9_convergence
from bondcontact.output.plotting import save

p = snakemake.params
with xr.open_dataset(snakemake.input.dataset) as ds:
    save(fig9(ds, at=p.at), snakemake.output.fig, dpi=p.dpi)
    save(fig9_convergence(ds, at=p.at), snakemake.output.convergence, dpi=p.dpi)
