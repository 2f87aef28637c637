# The paper's FE-versus-analytical claim (Sect. 4.2) under every reading tried, with signed differences and the
# one-constant fits (from the FE sweep's dataset), and the robustness of the verdict over a small FE grid of gaps
# and Poisson's ratios (config claims).


rule claims:
    input:
        dataset=rules.fe_dataset.output.dataset,
        code=code_of("studies.claims"),
    output:
        csv=report(
            "results/tables/claims.csv",
            caption="../report/claims.rst",
            category="Tables",
        ),
        readings="results/tables/claims_readings.csv",
        fits="results/tables/claims_fits.csv",
        references="results/tables/reference_models.csv",
        md="results/tables/claims.md",
    log:
        "logs/claims.log",
    benchmark:
        "results/benchmarks/claims.tsv"
    conda:
        "../envs/bondcontact.yaml"
    resources:
        mem_mb=500,
        runtime=5,
    params:
        tolerance_pp=lookup(dpath="claims/tolerance_pp", within=config),
        modulus_ratios=lookup(dpath="claims/modulus_ratios", within=config),
    script:
        "../scripts/claims.py"


rule claims_robustness:
    input:
        code=code_of("studies.claims_robustness", "studies.sweep", "studies.fe_dataset"),
    output:
        dataset=report(
            "results/datasets/claims_robustness.nc",
            caption="../report/claims_robustness_dataset.rst",
            category="Datasets",
        ),
    log:
        "logs/claims_robustness.log",
    benchmark:
        "results/benchmarks/claims_robustness.tsv"
    conda:
        "../envs/bondcontact.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        case=lookup(dpath="case", within=config),
        robustness=lookup(dpath="claims/robustness", within=config),
        rtol=lookup(dpath="fe/rtol", within=config),
        alpha=lookup(dpath="analytical/alpha", within=config),
    script:
        "../scripts/claims_robustness.py"


rule claims_robustness_table:
    input:
        dataset=rules.claims_robustness.output.dataset,
        code=code_of("studies.claims_robustness"),
    output:
        csv=report(
            "results/tables/claims_robustness.csv",
            caption="../report/claims_robustness.rst",
            category="Tables",
        ),
        md="results/tables/claims_robustness.md",
    log:
        "logs/claims_robustness_table.log",
    conda:
        "../envs/bondcontact.yaml"
    resources:
        mem_mb=500,
        runtime=5,
    params:
        tolerance_pp=lookup(dpath="claims/tolerance_pp", within=config),
    script:
        "../scripts/claims_robustness_table.py"
