# Figures for the report (snakemake --report results/<study>/report.html).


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


rule failed_runs:
    input:
        [study_path(f"{scene}/failed_runs.tsv") for scene in SCENES],
    output:
        report(
            study_path("tables/failed_runs.csv"),
            caption="../report/failed_runs.rst",
            category="Numerics",
            labels={"table": "failed runs"},
        ),
    log:
        study_path("logs/failed_runs.log"),
    params:
        scenes=SCENES,
    threads: 1
    script:
        "../scripts/failed_runs.py"
