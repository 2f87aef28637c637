"""Glue for rule unequal_batch: every lambda of one partner (Rj/Ri, Ej/Ei), or of every partner -> netCDF."""
import sys

sys.stderr = open(snakemake.log[0], "w")

from bondcontact.output.dataset import write_netcdf
from bondcontact.output.provenance import attach_provenance
from bondcontact.studies.unequal import partners_batch

p = snakemake.params
ds = partners_batch(p.partners, p.unequal["bond_radius_ratios"], p.case, p.unequal["modulus_ratio"], rtol=p.rtol,
                    loads=p.unequal["loads"])
if len(p.partners) == 1:
    (rho, eps), = p.partners
    which = {"partner_radius_ratio": rho, "partner_modulus_ratio": eps}
else:
    which = {"partners": p.partners}
attach_provenance(ds, config={"case": p.case, "unequal": p.unequal, "rtol": p.rtol, **which},
                  command=f"snakemake rule {snakemake.rule} (workflow/scripts/unequal_batch.py)")
write_netcdf(ds, snakemake.output.batch)
