"""Glue for rule fe_batch: every Rb/Rp of one Ep/Eb, for each of its loaded-section conditions -> one netCDF each."""
import sys

sys.stderr = open(snakemake.log[0], "w")

from bondcontact.output.dataset import write_netcdf
from bondcontact.output.provenance import attach_provenance
from bondcontact.studies.sweep import fe_batch

p, w = snakemake.params, snakemake.wildcards
for section, path in zip(p.loaded_sections, snakemake.output, strict=True):
    ds = fe_batch(float(w.modulus_ratio), p.bond_radius_ratios, p.case, loaded_section=section, rtol=p.rtol,
                  model=w.model)
    attach_provenance(ds, config={"case": p.case, "bond_radius_ratios": p.bond_radius_ratios, "rtol": p.rtol,
                                  "model": w.model, "modulus_ratio": float(w.modulus_ratio),
                                  "loaded_section": section},
                      command=f"snakemake rule {snakemake.rule} (workflow/scripts/fe_batch.py)")
    write_netcdf(ds, path)
