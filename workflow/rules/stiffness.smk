# The bond's full stiffness (docs/bond-stiffness.md): one FE batch per Ep/Eb (all Rb/Rp, both section
# conditions, the four loads), the dataset, the 3D cross-check table, the table of FE over each DEM code's
# formula, and one figure per load (all four from one job). Helpers: stiffness_batch_files(), stiffness_figure_files(),
# code_of(), figure_files() in common.smk.


rule stiffness_batch:
    input:
        code=code_of("studies.stiffness"),
    output:
        batch="results/fe/stiffness/mr{modulus_ratio}.nc",
    log:
        "logs/fe/stiffness/mr{modulus_ratio}.log",
    benchmark:
        "results/benchmarks/stiffness_batch/mr{modulus_ratio}.tsv"
    conda:
        "../envs/bondcontact.yaml"
    threads: 1
    resources:
        mem_mb=1500,
        runtime=60,
    params:
        case=lookup(dpath="case", within=config),
        stiffness=lookup(dpath="stiffness", within=config),
    script:
        "../scripts/stiffness_batch.py"


rule stiffness_dataset:
    input:
        batches=stiffness_batch_files(),
        code=code_of("studies.stiffness_dataset"),
    output:
        dataset=report(
            "results/datasets/bond_stiffness.nc",
            caption="../report/bond_stiffness.rst",
            category="Datasets",
        ),
    log:
        "logs/stiffness_dataset.log",
    conda:
        "../envs/bondcontact.yaml"
    resources:
        mem_mb=500,
        runtime=5,
    params:
        case=lookup(dpath="case", within=config),
        stiffness=lookup(dpath="stiffness", within=config),
    script:
        "../scripts/stiffness_dataset.py"


rule stiffness_3d:
    input:
        code=code_of("studies.stiffness"),
    output:
        csv=report(
            "results/tables/stiffness_3d.csv",
            caption="../report/stiffness_3d.rst",
            category="Tables",
        ),
        md="results/tables/stiffness_3d.md",
    log:
        "logs/stiffness_3d.log",
    benchmark:
        "results/benchmarks/stiffness_3d.tsv"
    conda:
        "../envs/bondcontact.yaml"
    threads: 1
    resources:
        mem_mb=3000,
        runtime=60,
    params:
        case=lookup(dpath="case", within=config),
        crosscheck=lookup(dpath="stiffness/crosscheck_3d", within=config),
    script:
        "../scripts/stiffness_3d.py"


rule stiffness_dem:
    input:
        dataset=rules.stiffness_dataset.output.dataset,
        code=code_of("studies.stiffness_dataset"),
    output:
        csv=report(
            "results/tables/stiffness_dem.csv",
            caption="../report/stiffness_dem.rst",
            category="Tables",
        ),
        md="results/tables/stiffness_dem.md",
        summary="results/tables/stiffness_dem_summary.csv",
    log:
        "logs/stiffness_dem.log",
    conda:
        "../envs/bondcontact.yaml"
    resources:
        mem_mb=500,
        runtime=5,
    params:
        bond_radius_ratios=lookup(
            dpath="stiffness/table_bond_radius_ratios", within=config
        ),
    script:
        "../scripts/stiffness_dem.py"


# One job draws the four figures: a job's start-up (Python, xarray, matplotlib: ~1 s) is most of a figure's
# cost, and a style change redraws all four anyway.
rule fig_stiffness:
    input:
        dataset=rules.stiffness_dataset.output.dataset,
        code=code_of("output.plotting"),
    output:
        report(
            stiffness_figure_files(),
            caption="../report/fig_stiffness.rst",
            category="Figures",
        ),
    log:
        "logs/fig_stiffness.log",
    conda:
        "../envs/bondcontact.yaml"
    resources:
        mem_mb=500,
        runtime=5,
    params:
        dpi=lookup(dpath="plot/dpi", within=config),
        loads=STIFFNESS_FIGURE_LOADS,
    script:
        "../scripts/fig_stiffness.py"
