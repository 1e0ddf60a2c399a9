# Report: every figure of the report (snakemake --report results/<study>/report.html) that a plot
# script draws from the analysis' tables and JSON. The figures a study's own script draws beside its
# table (target_se.png, knobs.png, protocols.png) come with it from analyse.smk.


rule plot_scene:
    input:
        ensemble=study_path("{scene}/ensemble.nc"),
        analysis=study_path("{scene}/analysis.json"),
        convergence=study_path("{scene}/tables/convergence.csv"),
    output:
        pdfs=report(
            study_path("{scene}/figures/pdfs.png"),
            caption="../report/pdfs.rst",
            category=case_category,
            subcategory="Distributions",
            labels={"scene": "{scene}", "figure": "PDFs"},
        ),
        profile=report(
            study_path("{scene}/figures/profile.png"),
            caption="../report/profile.rst",
            category=case_category,
            subcategory="Gravity profile",
            labels={"scene": "{scene}", "figure": "sigma_zz(h)"},
        ),
        convergence=report(
            study_path("{scene}/figures/error_vs_cpu.png"),
            caption="../report/error_vs_cpu.rst",
            category="Numerics",
            subcategory="Convergence",
            labels={"scene": "{scene}", "figure": "error vs CPU time"},
        ),
    log:
        study_path("{scene}/logs/plot_scene.log"),
    params:
        analysis=analysis_keys("pdf_bins"),
    threads: 1
    script:
        "../scripts/plot_scene.py"


rule plot_packing:
    input:
        run=lambda w: run_file(w.scene, first_seed(w.scene)),
    output:
        png=report(
            study_path("{scene}/figures/packing.png"),
            caption="../report/packing.rst",
            category=case_category,
            subcategory="Packing",
            labels={"scene": "{scene}", "figure": "packing"},
        ),
    log:
        study_path("{scene}/logs/plot_packing.log"),
    params:
        measurement=lambda w: control_point_keys(w.scene),
        mean_diameter=lambda w: scene_simulation(w.scene)["mean_diameter"],
    threads: 1
    script:
        "../scripts/plot_packing.py"


rule plot_study:
    input:
        summary=study_path("summary.json"),
    output:
        bp=report(
            study_path("figures/b_vs_P.png"),
            caption="../report/b_vs_P.rst",
            category="Case 2",
            subcategory="Shear diversity",
            labels={"figure": "b vs P (all scenes)"},
        ),
        application=report(
            study_path("figures/application.png"),
            caption="../report/application.rst",
            category="Application",
            labels={"figure": "CV95 against N"},
        ),
    log:
        study_path("logs/plot_study.log"),
    threads: 1
    script:
        "../scripts/plot_study.py"


rule plot_independence:
    input:
        json=study_path("independence.json"),
    output:
        correlation=report(
            study_path("figures/correlation.png"),
            caption="../report/correlation.rst",
            category="Independence",
            labels={"figure": "correlation against distance"},
        ),
        frame=report(
            study_path("figures/frame.png"),
            caption="../report/frame.rst",
            category="Application",
            labels={"figure": "measured frame CV95 against N"},
        ),
    log:
        study_path("logs/plot_independence.log"),
    threads: 1
    script:
        "../scripts/plot_independence.py"


rule plot_bands:
    input:
        json=study_path("{scene}/band_tests.json"),
    output:
        figure=report(
            study_path("{scene}/figures/band_ccdf.png"),
            caption="../report/band_ccdf.rst",
            category=case_category,
            subcategory="Band distributions",
            labels={"scene": "{scene}", "figure": "band CCDFs"},
        ),
    log:
        study_path("{scene}/logs/plot_bands.log"),
    threads: 1
    script:
        "../scripts/plot_bands.py"
