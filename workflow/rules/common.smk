# Config checks (before any job runs) and helpers shared by the rule files.
import numpy as np
from snakemake.utils import validate

from bondcontact.codedeps import module_files
from bondcontact.config import check_values
from bondcontact.fem.models import resolve_model

# Snakemake's validate imports pandas (to test for a DataFrame), but so does Snakemake's own params check of
# every job (persistence._serialize_param), even on a no-op: jsonschema called directly saved nothing (measured).
validate(config, schema="../schemas/config.schema.yaml")
check_values(config)  # NaN and infinities, which JSON Schema cannot express


def code_of(*modules):
    """The package's source files the named modules import, transitively: a rule reruns when any of them changes."""
    return module_files(*modules)


def analytical_bond_radius_ratios():
    """The Rb/Rp grid of the analytical sweep, from config analytical/bond_radius_ratio_grid."""
    grid = config["analytical"]["bond_radius_ratio_grid"]
    return np.linspace(grid["start"], grid["stop"], grid["num"]).round(12).tolist()


def figure_files(name):
    """results/figures/<name>.<format> for every format in config plot/formats."""
    return expand(
        "results/figures/{name}.{ext}", name=name, ext=config["plot"]["formats"]
    )


def fe_model():
    """The FE model config fe/model stands for ("auto" resolves to the cheapest that can do the case)."""
    return resolve_model(config["fe"]["model"])[0]


def fe_dataset_file():
    """The FE sweep's dataset, named after the model that made it."""
    return f"results/datasets/fe_{fe_model()}.nc"


#: one FE batch file: an Ep/Eb and loaded-section condition of config fe/, all of fe/bond_radius_ratios in it
FE_BATCH = "results/fe/{model}/mr{modulus_ratio}_{loaded_section}.nc"


def fe_batch_files():
    """Every FE batch file of config fe/: one per Ep/Eb and loaded-section condition."""
    return expand(
        FE_BATCH,
        model=fe_model(),
        modulus_ratio=[f"{x:g}" for x in config["fe"]["modulus_ratios"]],
        loaded_section=config["fe"]["loaded_section"],
    )


def fe_batch_per_section():
    """True if rule fe_batch runs one job per Ep/Eb and section (config fe/jobs), False if one per Ep/Eb."""
    return config["fe"]["jobs"] == "per_section"


def fe_batch_outputs():
    """The files one fe_batch job writes: its section's, or (config fe/jobs: per_modulus_ratio) every section's."""
    if fe_batch_per_section():
        return [FE_BATCH]
    return expand(
        FE_BATCH, loaded_section=config["fe"]["loaded_section"], allow_missing=True
    )


def fe_batch_job_file(prefix, suffix):
    """A file of one fe_batch job (its log, its benchmark): ``<prefix>_<section><suffix>`` per section,
    ``<prefix><suffix>`` per Ep/Eb."""
    if fe_batch_per_section():
        return f"{prefix}_{{loaded_section}}{suffix}"
    return f"{prefix}{suffix}"


def fe_batch_sections(wildcards):
    """The loaded-section conditions an fe_batch job solves, in the order of its outputs."""
    if fe_batch_per_section():
        return [wildcards.loaded_section]
    return config["fe"]["loaded_section"]


#: the rows of one group of the extremes matrix (config extremes/groups)
EXTREMES_GROUP = "results/extremes/{group}.json"
#: the name of the one extremes job's log and benchmark, with config extremes/jobs: one
EXTREMES_ALL_GROUPS = "all_groups"


def extremes_outputs():
    """The files one extremes_group job writes: its group's, or (config extremes/jobs: one) every group's."""
    if config["extremes"]["jobs"] == "per_group":
        return [EXTREMES_GROUP]
    return expand(EXTREMES_GROUP, group=config["extremes"]["groups"])


def extremes_job_file(prefix, suffix):
    """A file of one extremes_group job (its log, its benchmark): named after its group, or all_groups."""
    if config["extremes"]["jobs"] == "per_group":
        return f"{prefix}{{group}}{suffix}"
    return f"{prefix}{EXTREMES_ALL_GROUPS}{suffix}"


def extremes_groups(wildcards):
    """The groups an extremes_group job solves, in the order of its outputs."""
    if config["extremes"]["jobs"] == "per_group":
        return [wildcards.group]
    return config["extremes"]["groups"]


#: the loads of the stiffness figures (results/figures/stiffness_<load>.<format>, one rule job draws all)
STIFFNESS_FIGURE_LOADS = ["normal", "torsion", "bending", "shear"]


def stiffness_figure_files():
    """results/figures/stiffness_<load>.<format> for each load of STIFFNESS_FIGURE_LOADS, load by load."""
    return [
        f for load in STIFFNESS_FIGURE_LOADS for f in figure_files(f"stiffness_{load}")
    ]


#: the one batch of every partner, with config unequal/jobs: one
UNEQUAL_ALL_PARTNERS = "all_partners"


def unequal_batch_files():
    """One FE batch per partner (Rj/Ri, Ej/Ei) of config unequal/ (each holds all of unequal/bond_radius_ratios),
    or a single one of every partner with config unequal/jobs: one."""
    if config["unequal"]["jobs"] == "one":
        return [f"results/unequal/{UNEQUAL_ALL_PARTNERS}.nc"]
    return expand(
        "results/unequal/rr{partner_radius_ratio}_er{partner_modulus_ratio}.nc",
        partner_radius_ratio=[
            f"{x:g}" for x in config["unequal"]["partner_radius_ratios"]
        ],
        partner_modulus_ratio=[
            f"{x:g}" for x in config["unequal"]["partner_modulus_ratios"]
        ],
    )


def unequal_partners(wildcards):
    """The (Rj/Ri, Ej/Ei) an unequal_batch job solves (the one its file names, or all of config unequal/)."""
    if wildcards.partners == UNEQUAL_ALL_PARTNERS:
        u = config["unequal"]
        return [
            [rho, eps]
            for rho in u["partner_radius_ratios"]
            for eps in u["partner_modulus_ratios"]
        ]
    rho, eps = wildcards.partners.removeprefix("rr").split("_er")
    return [[float(rho), float(eps)]]


def meridian_field_files():
    """One axisymmetric field solve per Rb/Rp of config fields/ (Fig. 11)."""
    return expand(
        "results/fields/meridian_rb{bond_radius_ratio}.nc",
        bond_radius_ratio=[f"{x:g}" for x in config["fields"]["bond_radius_ratios"]],
    )


def stiffness_batch_files():
    """One stiffness batch per Ep/Eb of config stiffness/ (each holds all Rb/Rp, both section conditions)."""
    return expand(
        "results/fe/stiffness/mr{modulus_ratio}.nc",
        modulus_ratio=[f"{x:g}" for x in config["stiffness"]["modulus_ratios"]],
    )


#: one Fig. 9 loading path
NONLINEAR_CASE = "results/fe/nonlinear/mr{modulus_ratio}_{law}_f{fillet_ratio}.nc"


def nonlinear_cases():
    """Each Fig. 9 loading path of config nonlinear and of its radius study, once: (Ep/Eb, law, fillet radius)
    as their file names write them."""
    n, study = config["nonlinear"], config["nonlinear"]["radius_study"]
    ratios = [f"{x:g}" for x in n["modulus_ratios"]]
    cases = [
        (mr, law, f"{f:g}")
        for mr in ratios
        for law in n["laws"]
        for f in n["fillet_ratios"]
    ]
    cases += [
        (mr, study["law"], f"{f:g}") for mr in ratios for f in study["fillet_ratios"]
    ]
    return list(dict.fromkeys(cases))


def nonlinear_case_files():
    """One Fig. 9 loading path per Ep/Eb, law and fillet radius of config nonlinear, and of its radius study."""
    return [
        NONLINEAR_CASE.format(modulus_ratio=mr, law=law, fillet_ratio=f)
        for mr, law, f in nonlinear_cases()
    ]


def nonlinear_outputs():
    """The files one fe_nonlinear_case job writes: its path's, or (config nonlinear/jobs: one) every path's."""
    if config["nonlinear"]["jobs"] == "per_case":
        return [NONLINEAR_CASE]
    return nonlinear_case_files()


def nonlinear_job_file(prefix, suffix):
    """A file of one fe_nonlinear_case job (its log, its benchmark): named after its path, or all_cases."""
    if config["nonlinear"]["jobs"] == "per_case":
        return f"{prefix}mr{{modulus_ratio}}_{{law}}_f{{fillet_ratio}}{suffix}"
    return f"{prefix}all_cases{suffix}"


def nonlinear_job_cases(wildcards):
    """The loading paths an fe_nonlinear_case job solves, (Ep/Eb, law, fillet radius), in the order of its outputs."""
    if config["nonlinear"]["jobs"] == "per_case":
        return [[wildcards.modulus_ratio, wildcards.law, wildcards.fillet_ratio]]
    return [list(case) for case in nonlinear_cases()]


def unequal_lateral_figures():
    """The unequal pairs' lateral-load figure, if config unequal/loads has a load beyond normal."""
    loads = set(config["unequal"]["loads"]) - {"normal"}
    return figure_files("unequal_lateral") if loads else []


def get_final_output():
    return [
        "results/datasets/analytical.nc",
        *figure_files("fig6"),
        fe_dataset_file(),  # fe.smk
        "results/tables/claims.csv",  # claims.smk
        "results/tables/claims.md",
        "results/tables/claims_robustness.md",
        *figure_files("fig10"),
        *figure_files("fig12"),
        *figure_files("fig11"),
        *figure_files("fig11_layer"),
        "results/tables/layer_uniformity.csv",  # fields.smk
        "results/tables/layer_share.md",
        "results/tables/accuracy_vs_cost.csv",  # accuracy.smk
        "results/tables/accuracy_vs_cost.md",
        *figure_files("accuracy_vs_cost"),
        "results/datasets/fe_nonlinear.nc",
        *figure_files("fig9"),
        *figure_files("fig9_convergence"),
        "results/tables/fig9_nonlinearity.csv",  # nonlinear.smk
        "results/tables/fig9_convergence.csv",
        "results/tables/extremes.csv",
        "results/tables/extremes.md",  # extremes.smk
        "results/datasets/unequal_pairs.nc",  # unequal.smk
        "results/tables/unequal_rules.csv",
        "results/tables/unequal_rules_summary.csv",
        "results/tables/unequal_rules.md",
        *figure_files("unequal_pairs"),
        *unequal_lateral_figures(),
        "results/datasets/bond_stiffness.nc",
        "results/tables/stiffness_3d.csv",
        "results/tables/stiffness_3d.md",
        "results/tables/stiffness_dem.csv",
        "results/tables/stiffness_dem.md",
        "results/tables/stiffness_dem_summary.csv",
        *stiffness_figure_files(),  # stiffness.smk
        "paper/build/reproduction.html",  # report.smk
        "ro-crate-metadata.json",  # report.smk: the run folder as an RO-Crate
    ]
