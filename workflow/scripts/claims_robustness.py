"""Glue for rule claims_robustness: FE at the claims' Rb/Rp over config claims/robustness's gaps and nu -> netCDF."""
import sys

sys.stderr = open(snakemake.log[0], "w")

from bondcontact.output.dataset import write_netcdf
from bondcontact.output.provenance import attach_provenance
from bondcontact.studies.claims_robustness import robustness_study

p = snakemake.params
r = p.robustness
ds = robustness_study(p.case, r["gap_ratios"], r["poissons"], modulus_ratio=r["modulus_ratio"],
                      loaded_section=r["loaded_section"], rtol=p.rtol, alpha=p.alpha, log=sys.stderr)
attach_provenance(ds, config={"case": p.case, "claims": {"robustness": r}, "fe": {"rtol": p.rtol}},
                  command=f"snakemake rule {snakemake.rule} (workflow/scripts/claims_robustness.py)")
write_netcdf(ds, snakemake.output.dataset)
