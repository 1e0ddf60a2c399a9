# Figures for the report (snakemake --report results/report.html).


rule plot_scene:
    input:
        ensemble="results/{scene}/ensemble.nc",
        analysis="results/{scene}/analysis.json",
        convergence="results/{scene}/tables/convergence.csv",
    output:
        pdfs=report(
            "results/{scene}/figures/pdfs.png",
            caption="../report/pdfs.rst",
            category=case_category,
            subcategory="Distributions",
            labels={"scene": "{scene}", "figure": "PDFs"},
        ),
        profile=report(
            "results/{scene}/figures/profile.png",
            caption="../report/profile.rst",
            category=case_category,
            subcategory="Gravity profile",
            labels={"scene": "{scene}", "figure": "sigma_zz(h)"},
        ),
        convergence=report(
            "results/{scene}/figures/error_vs_cpu.png",
            caption="../report/error_vs_cpu.rst",
            category="Numerics",
            subcategory="Convergence",
            labels={"scene": "{scene}", "figure": "error vs CPU time"},
        ),
    log:
        "results/{scene}/logs/plot_scene.log",
    params:
        analysis=config["analysis"],
    threads: 1
    script:
        "../scripts/plot_scene.py"


rule plot_packing:
    input:
        run=lambda w: run_file(w.scene, scene_seeds(w.scene)[0]),
    output:
        png=report(
            "results/{scene}/figures/packing.png",
            caption="../report/packing.rst",
            category=case_category,
            subcategory="Packing",
            labels={"scene": "{scene}", "figure": "packing"},
        ),
    log:
        "results/{scene}/logs/plot_packing.log",
    params:
        measurement=lambda w: scene_measurement(w.scene),
        mean_diameter=lambda w: scene_simulation(w.scene)["mean_diameter"],
    threads: 1
    script:
        "../scripts/plot_packing.py"


rule plot_study:
    input:
        summary="results/summary.json",
    output:
        bp=report(
            "results/figures/b_vs_P.png",
            caption="../report/b_vs_P.rst",
            category="Case 2",
            subcategory="Shear diversity",
            labels={"figure": "b vs P (all scenes)"},
        ),
        application=report(
            "results/figures/application.png",
            caption="../report/application.rst",
            category="Application",
            labels={"figure": "CV95 against N"},
        ),
    log:
        "results/logs/plot_study.log",
    threads: 1
    script:
        "../scripts/plot_study.py"


rule failed_runs:
    input:
        [f"results/{scene}/failed_runs.tsv" for scene in SCENES],
    output:
        report(
            "results/tables/failed_runs.csv",
            caption="../report/failed_runs.rst",
            category="Numerics",
            labels={"table": "failed runs"},
        ),
    log:
        "results/logs/failed_runs.log",
    params:
        scenes=SCENES,
    threads: 1
    script:
        "../scripts/failed_runs.py"
