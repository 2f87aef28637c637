"""Glue for rule atlas_fit: fit each load's closed form (and the evaluator's reference) on part of the atlas;
both surrogates' errors on unseen points."""
import sys

sys.stderr = open(snakemake.log[0], "w")

import json

import xarray as xr

from bondcontact.output.dataset import write_csv, write_text
from bondcontact.studies.atlas_fit import (SYMBOLS, error_rows, evaluator_errors, fit_constants, fit_lateral,
                                           fit_reference, unequal_errors)
from bondcontact.surrogate import closed_form as cf
from bondcontact.surrogate import closed_form_lateral as cl

with xr.open_dataset(snakemake.input.atlas) as atlas, xr.open_dataset(snakemake.input.points) as points:
    atlas, points = atlas.load(), points.load()
params, fit, reference = {}, None, {}
if "kn" in atlas:  # an atlas of the lateral loads alone (config/atlas-lateral.yaml) has no normal load to fit
    fit = fit_constants(atlas, points)
    if (ref := fit_reference(atlas, points, "normal", fit)) is not None:
        reference["normal"] = ref
    params["normal"] = [(reference.get("normal") or fit)["constants"][n] for n in cf.PARAMETER_NAMES]
lateral = {}
for load in cl.LOADS:
    if SYMBOLS[load] in atlas:
        lateral[load] = fit_lateral(atlas, points, load)
        if (ref := fit_reference(atlas, points, load, lateral[load])) is not None:
            reference[load] = ref
        params[load] = [(reference.get(load) or lateral[load])["constants"][n] for n in cl.PARAMETER_NAMES[load]]
if "shear" in params:
    params["coupling"] = params["shear"]  # the coupling's reference: the statics times the shear's closed form
evaluator = {load: evaluator_errors(snakemake.input.atlas, points, atlas, params=p, load=load)
             for load, p in params.items() if SYMBOLS[load] in atlas}
unequal = {load: e for load in SYMBOLS if (e := unequal_errors(snakemake.input.atlas, atlas, points, load))}
provenance = {key: atlas.attrs.get(key, "") for key in ("git_commit", "git_dirty", "config_sha256", "date_created",
                                                       "rtol")}
if fit is not None:
    fit.pop("atlas")
record = {"closed_form": fit, "closed_form_lateral": lateral, "evaluator_reference": reference,
          "evaluator": evaluator, "unequal": unequal,
          "atlas": provenance,
          "made_by": f"snakemake rule {snakemake.rule} (workflow/scripts/atlas_fit.py) from {snakemake.input.atlas} "
                     f"and {snakemake.input.points}"}
print(json.dumps(record, indent=1), file=sys.stderr)
write_text(json.dumps(record, indent=1, sort_keys=True) + "\n", snakemake.output.surrogates)
rows = error_rows(fit["errors"], "closed form") if fit is not None else []
for load, rec in lateral.items():
    rows += error_rows(rec["errors"], f"closed form ({load})")
write_csv(rows, snakemake.output.closed_form)
rows = [row for load, e in evaluator.items() for row in error_rows(e, f"atlas evaluator ({load})")]
rows += [row for load, e in unequal.items() for row in error_rows(e, f"unequal-radius factor ({load})")]
write_csv(rows, snakemake.output.evaluator)
