# Every grain of every packing: run files → <scene>/grains.nc; the spatial correlation of
# the cell stress along the bands at the control heights and the buried frame as sliding windows
# (<scene>/correlation.json); the study's independence tables and figures.


rule gather_grains:
    input:
        runs=scene_runs,
    output:
        grains=study_path("{scene}/grains.nc"),
    log:
        study_path("{scene}/logs/gather_grains.log"),
    benchmark:
        study_path("{scene}/benchmarks/gather_grains.tsv")
    params:
        study=STUDY,
        simulation=lambda w: scene_simulation(w.scene),
        measurement=lambda w: scene_measurement(w.scene),
        case=lambda w: scene_case(w.scene),
    threads: 1
    resources:
        runtime=grains_runtime,
    script:
        "../scripts/gather_grains.py"


rule correlate_scene:
    input:
        grains=study_path("{scene}/grains.nc"),
        ensemble=study_path("{scene}/ensemble.nc"),
    output:
        json=study_path("{scene}/correlation.json"),
        correlogram=study_path("{scene}/tables/correlogram.csv"),
    log:
        study_path("{scene}/logs/correlate_scene.log"),
    benchmark:
        study_path("{scene}/benchmarks/correlate_scene.tsv")
    params:
        analysis=analysis_keys("correlation", "level", "seed", "load_level"),
        application={k: config["analysis"]["application"][k] for k in ("n_values", "quantile", "trials")},
        measurement=lambda w: scene_measurement(w.scene),
    threads: 1
    script:
        "../scripts/correlate_scene.py"


rule independence:
    input:
        correlations=expand(study_path("{scene}/correlation.json"), scene=GRAIN_SCENES),
        ensembles=all_ensembles(),
        analyses=expand(study_path("{scene}/analysis.json"), scene=SCENES),
    output:
        json=study_path("independence.json"),
        correlation=report(
            study_path("tables/correlation.csv"),
            caption="../report/correlation_table.rst",
            category="Independence",
            labels={"table": "correlation lengths"},
        ),
        normal_shear=report(
            study_path("tables/normal_shear.csv"),
            caption="../report/normal_shear.rst",
            category="Independence",
            labels={"table": "normal-shear correlation (iii)"},
        ),
        frame=report(
            study_path("tables/frame.csv"),
            caption="../report/frame_table.rst",
            category="Application",
            labels={"table": "measured frame CV95 against N"},
        ),
        packing_sample=report(
            study_path("tables/packing_sample.csv"),
            caption="../report/packing_sample.rst",
            category="Independence",
            labels={"table": "packing sample against the ensemble"},
        ),
    log:
        study_path("logs/independence.log"),
    params:
        analysis=analysis_keys("correlation", "level", "seed"),
        scenes=SCENES,
    threads: 1
    script:
        "../scripts/independence.py"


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
