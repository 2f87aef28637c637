rule fig6:
    input:
        dataset=rules.analytical.output.dataset,
        code=package_module("plotting"),
    output:
        figure_files("fig6"),
    log:
        "logs/fig6.log",
    params:
        dpi=lookup(dpath="plot/dpi", within=config),
    conda:
        "../envs/bondcontact.yaml"
    script:
        "../scripts/fig6.py"
