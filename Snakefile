# bondcontact: reproduce Pilkavicius, Kacianauskas & Norkus (2012).
# Wiring only: the physics is in src/bondcontact, the helpers in workflow/rules/common.smk.
from snakemake.utils import min_version

min_version("9.0")


configfile: "config/config.yaml"


include: "workflow/rules/common.smk"
include: "workflow/rules/analytical.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/fe.smk"
include: "workflow/rules/claims.smk"
include: "workflow/rules/fields.smk"
include: "workflow/rules/accuracy.smk"
include: "workflow/rules/nonlinear.smk"
include: "workflow/rules/extremes.smk"
include: "workflow/rules/unequal.smk"
include: "workflow/rules/stiffness.smk"
include: "workflow/rules/report.smk"


# Jobs of seconds that read a dataset and write a figure or a table: on a cluster they run in the
# Snakemake process itself, as a queued job's start-up would cost more than the work. Not stiffness_dem:
# ci/slurm/run-smoke.sh makes it fail on purpose as a SLURM job (a localrule has no SLURM log).
localrules:
    all,
    analytical,
    fig6,
    fig6_table,
    fe_dataset,
    claims,
    fig10,
    fig12,
    fig11,
    layer_uniformity,
    fig_accuracy,
    fig9,
    fig9_table,
    extremes_table,
    fe_nonlinear,
    stiffness_dataset,
    fig_stiffness,
    unequal_dataset,
    unequal_rules,
    fig_unequal,
    fig_unequal_lateral,
    claims_robustness_table,
    reproduction_report,
    manifest,


if config["atlas"]["build"]:  # `make atlas`; not part of the default target

    include: "workflow/rules/atlas_common.smk"
    include: "workflow/rules/atlas.smk"


rule all:
    default_target: True
    input:
        get_final_output(),
