# Analysis: ensemble.nc → per-scene analysis, the buried-frame application, the study summary.


rule analyse_scene:
    input:
        ensemble="results/{scene}/ensemble.nc",
    output:
        analysis="results/{scene}/analysis.json",
        convergence="results/{scene}/tables/convergence.csv",
    log:
        "results/{scene}/logs/analyse_scene.log",
    params:
        analysis=config["analysis"],
    threads: 1
    script:
        "../scripts/analyse_scene.py"


rule application:
    input:
        ensemble=application_ensemble(),
    output:
        json="results/application.json",
        table=report(
            "results/tables/application.csv",
            caption="../report/application_table.rst",
            category="Application",
            labels={"table": "CV95 against N"},
        ),
    log:
        "results/logs/application.log",
    params:
        analysis=config["analysis"],
    threads: 1
    script:
        "../scripts/run_application.py"


rule summary:
    input:
        scenes=expand("results/{scene}/analysis.json", scene=SCENES),
        application="results/application.json",
    output:
        summary="results/summary.json",
        components=report(
            "results/tables/components.csv",
            caption="../report/components.rst",
            category="Numerics",
            subcategory="Tables",
            labels={"table": "points and components"},
        ),
        scenes=report(
            "results/tables/scenes.csv",
            caption="../report/scenes.rst",
            category="Numerics",
            subcategory="Tables",
            labels={"table": "scenes"},
        ),
        rotation=report(
            "results/tables/rotation.csv",
            caption="../report/rotation.rst",
            category="Numerics",
            subcategory="Tables",
            labels={"table": "principal-axis rotation"},
        ),
        bp_points="results/tables/bp_points.csv",
        bp_regression=report(
            "results/tables/bp_regression.csv",
            caption="../report/bp_regression.rst",
            category="Numerics",
            subcategory="Tables",
            labels={"table": "b-P regression"},
        ),
    log:
        "results/logs/summary.log",
    params:
        analysis=config["analysis"],
    threads: 1
    script:
        "../scripts/summarise.py"
