"""Glue for rule fe_nonlinear_case: each of its Ep/Eb, law and fillet of config nonlinear along its loading path
-> one netCDF each."""
import sys

sys.stderr = open(snakemake.log[0], "w")

from bondcontact.case import BondedPair
from bondcontact.output.dataset import write_netcdf
from bondcontact.output.provenance import attach_provenance
from bondcontact.studies.fig9 import curve_dataset

p = snakemake.params
for (modulus_ratio, law, fillet_ratio), path in zip(p.cases, snakemake.output, strict=True):
    case = BondedPair(bond_radius_ratio=p.bond_radius_ratio, modulus_ratio=float(modulus_ratio),
                      **{**p.case, "overlap_ratio": p.probe_overlap_ratio})
    ds = curve_dataset(case, p.overlap_ratios, p.mesh_scales, p.loaded_section, log=sys.stderr, law=law,
                       fillet_ratio=float(fillet_ratio), max_cuts=p.max_cuts)
    attach_provenance(ds, config={"case": p.case, "bond_radius_ratio": p.bond_radius_ratio,
                                  "modulus_ratio": float(modulus_ratio), "law": law,
                                  "fillet_ratio": float(fillet_ratio), "overlap_ratios": p.overlap_ratios,
                                  "mesh_scales": p.mesh_scales, "loaded_section": p.loaded_section},
                      command=f"snakemake rule {snakemake.rule} (workflow/scripts/fe_nonlinear_case.py)")
    write_netcdf(ds, path)
