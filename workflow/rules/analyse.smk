# Analysis: ensemble.nc → per-scene analysis, the buried-frame application, the study summary.


rule analyse_scene:
    input:
        ensemble=study_path("{scene}/ensemble.nc"),
    output:
        analysis=study_path("{scene}/analysis.json"),
        convergence=study_path("{scene}/tables/convergence.csv"),
    log:
        study_path("{scene}/logs/analyse_scene.log"),
    params:
        analysis=analysis_keys("level", "seed", "ks_mc", "rotation_bootstrap", "load_level"),
    threads: 1
    script:
        "../scripts/analyse_scene.py"


rule application:
    input:
        ensemble=application_ensemble(),
        # the scene's analysis: the fixed principal frame of the point (one θ for analysis and application)
        analysis=application_analysis(),
    output:
        json=study_path("application.json"),
        table=report(
            study_path("tables/application.csv"),
            caption="../report/application_table.rst",
            category="Application",
            labels={"table": "CV95 against N"},
        ),
    log:
        study_path("logs/application.log"),
    params:
        analysis=analysis_keys("application", "seed", "level"),
    threads: 1
    script:
        "../scripts/run_application.py"


rule summary:
    input:
        scenes=expand(study_path("{scene}/analysis.json"), scene=SCENES),
        application=study_path("application.json"),
        # the decision trail of every scene with a target (workflow/rules/adaptive.smk)
        targets=target_trails(),
    output:
        summary=study_path("summary.json"),
        components=report(
            study_path("tables/components.csv"),
            caption="../report/components.rst",
            category="Numerics",
            subcategory="Tables",
            labels={"table": "points and components"},
        ),
        scenes=report(
            study_path("tables/scenes.csv"),
            caption="../report/scenes.rst",
            category="Numerics",
            subcategory="Tables",
            labels={"table": "scenes"},
        ),
        rotation=report(
            study_path("tables/rotation.csv"),
            caption="../report/rotation.rst",
            category="Numerics",
            subcategory="Tables",
            labels={"table": "principal-axis rotation"},
        ),
        bp_points=study_path("tables/bp_points.csv"),
        bp_regression=report(
            study_path("tables/bp_regression.csv"),
            caption="../report/bp_regression.rst",
            category="Numerics",
            subcategory="Tables",
            labels={"table": "b-P regression"},
        ),
    log:
        study_path("logs/summary.log"),
    params:
        analysis=analysis_keys("level"),
    threads: 1
    script:
        "../scripts/summarise.py"
