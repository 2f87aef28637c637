# The stiffness atlas (bondcontact.studies.atlas): FE batches over config atlas/, their merge, the FE check
# points off the grid, the closed-form fit, the evaluator's measured error, the DEM codes' defaults against
# the atlas, and the figures. Included only when config atlas/build is true (`make atlas`), so `make
# reproduce` never builds it. One job = one gap and Rj/Ri: every Rb, Ep/Eb and Poisson pair of it.
# seconds of work each: on a cluster they run in the Snakemake process (the batches are the SLURM jobs)
# Helpers: workflow/rules/atlas_common.smk.


localrules:
    atlas_dataset,
    atlas_cost,
    atlas_fit,
    atlas_dem,
    fig_atlas,
    fig_atlas_dem,
    atlas_all,


rule atlas_batch:
    input:
        code=code_of("studies.atlas", "fem.loads"),
    output:
        batch="results/atlas/batches/{atlas_job}.nc",
    log:
        "logs/atlas/{atlas_job}.log",
    benchmark:
        "results/benchmarks/atlas/{atlas_job}.tsv"
    conda:
        "../envs/bondcontact.yaml"
    threads: 1
    resources:
        mem_mb=4000,
        runtime=120,
    params:
        job=atlas_job,
        # only what a batch solves: editing the check points or the other axes' lists reruns no batch
        rtol=lookup(dpath="atlas/rtol", within=config),
        loads=lookup(dpath="atlas/loads", within=config),
        bond_radius_ratios=lookup(dpath="atlas/bond_radius_ratios", within=config),
        modulus_ratios=lookup(dpath="atlas/modulus_ratios", within=config),
    script:
        "../scripts/atlas_batch.py"


rule atlas_dataset:
    input:
        batches=expand("results/atlas/batches/{atlas_job}.nc", atlas_job=ATLAS_JOBS),
        code=code_of("studies.atlas"),
    output:
        dataset=report(
            "results/datasets/stiffness_atlas.nc",
            caption="../report/atlas.rst",
            category="Datasets",
        ),
    log:
        "logs/atlas_dataset.log",
    conda:
        "../envs/bondcontact.yaml"
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        atlas=lookup(dpath="atlas", within=config),
    script:
        "../scripts/atlas_dataset.py"


rule atlas_cost:
    input:
        batches=rules.atlas_dataset.input.batches,
        benchmarks=expand(
            "results/benchmarks/atlas/{atlas_job}.tsv", atlas_job=ATLAS_JOBS
        ),
        code=code_of("studies.atlas_cost"),
    output:
        csv=report(
            "results/tables/atlas_cost.csv",
            caption="../report/atlas.rst",
            category="Tables",
        ),
        loads="results/tables/atlas_cost_loads.csv",
    log:
        "logs/atlas_cost.log",
    conda:
        "../envs/bondcontact.yaml"
    params:
        atlas=lookup(dpath="atlas", within=config),
        default_config=str(Path(workflow.basedir) / "config" / "config.yaml"),
    script:
        "../scripts/atlas_cost.py"


rule atlas_check_points:
    input:
        code=code_of("studies.atlas_strata", "fem.loads"),
    output:
        points="results/atlas/check_points.nc",
    log:
        "logs/atlas_check_points.log",
    benchmark:
        "results/benchmarks/atlas_check_points.tsv"
    conda:
        "../envs/bondcontact.yaml"
    threads: 1
    resources:
        mem_mb=4000,
        runtime=120,
    params:
        atlas=lookup(dpath="atlas", within=config),
    script:
        "../scripts/atlas_check_points.py"


rule atlas_fit:
    input:
        atlas=rules.atlas_dataset.output.dataset,
        points=rules.atlas_check_points.output.points,
        code=code_of(
            "studies.atlas_fit", "surrogate.evaluator", "surrogate.closed_form_lateral"
        ),
    output:
        surrogates="results/atlas/surrogates.json",
        closed_form=report(
            "results/tables/atlas_closed_form.csv",
            caption="../report/atlas_fit.rst",
            category="Tables",
        ),
        evaluator="results/tables/atlas_evaluator.csv",
    log:
        "logs/atlas_fit.log",
    conda:
        "../envs/bondcontact.yaml"
    resources:
        mem_mb=1000,
        runtime=10,
    script:
        "../scripts/atlas_fit.py"


rule atlas_dem:
    input:
        atlas=rules.atlas_dataset.output.dataset,
        code=code_of("studies.atlas_dem"),
    output:
        ratios="results/atlas/dem_ratios.nc",
        csv=report(
            "results/tables/atlas_dem_codes.csv",
            caption="../report/atlas_dem.rst",
            category="Tables",
        ),
        md="results/tables/atlas_dem_codes.md",
    log:
        "logs/atlas_dem.log",
    conda:
        "../envs/bondcontact.yaml"
    resources:
        mem_mb=1000,
        runtime=10,
    script:
        "../scripts/atlas_dem.py"


rule fig_atlas_dem:
    input:
        ratios=rules.atlas_dem.output.ratios,
        code=code_of("output.atlas_plots"),
    output:
        report(
            figure_files("atlas_dem"),
            caption="../report/atlas_dem.rst",
            category="Figures",
        ),
    log:
        "logs/fig_atlas_dem.log",
    conda:
        "../envs/bondcontact.yaml"
    params:
        dpi=lookup(dpath="plot/dpi", within=config),
    script:
        "../scripts/fig_atlas_dem.py"


rule fig_atlas:
    input:
        atlas=rules.atlas_dataset.output.dataset,
        points=rules.atlas_check_points.output.points,
        surrogates=rules.atlas_fit.output.surrogates,
        code=code_of("output.atlas_plots", "studies.atlas_fit"),
    output:
        kn=report(
            figure_files("atlas_kn"), caption="../report/atlas.rst", category="Figures"
        ),
        errors=report(
            figure_files("atlas_errors"),
            caption="../report/atlas_fit.rst",
            category="Figures",
        ),
    log:
        "logs/fig_atlas.log",
    conda:
        "../envs/bondcontact.yaml"
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        dpi=lookup(dpath="plot/dpi", within=config),
    script:
        "../scripts/fig_atlas.py"


rule atlas_all:
    input:
        atlas_outputs(),
