# Gather: a scene's runs into one dataset each (workflow/DATASET.md). Its extracts →
# <scene>/ensemble.nc and the failed runs (<scene>/failed_runs.tsv, and across scenes
# tables/failed_runs.csv); its run files → <scene>/grains.nc, every grain of every packing (a scene
# with gather.grains false has none). A scene with a `target:` is gathered over every batch its
# decisions requested (seeds.smk).


rule gather:
    input:
        extracts=scene_extracts,
    output:
        ensemble=study_path("{scene}/ensemble.nc"),
        failed=study_path("{scene}/failed_runs.tsv"),
    log:
        study_path("{scene}/logs/gather.log"),
    benchmark:
        study_path("{scene}/benchmarks/gather.tsv")
    params:
        study=STUDY,
        simulation=lambda w: scene_simulation(w.scene),
        measurement=lambda w: scene_measurement(w.scene),
        case=lambda w: scene_case(w.scene),
    threads: 1
    script:
        "../scripts/gather.py"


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
