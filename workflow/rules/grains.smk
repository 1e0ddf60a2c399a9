# Every grain of every packing (issue 16): run files → <scene>/grains.nc; the spatial correlation of
# the cell stress along the bands at the control heights and the buried frame as sliding windows
# (<scene>/correlation.json).


include: "grains_common.smk"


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
        analysis=config["analysis"],
        measurement=lambda w: scene_measurement(w.scene),
    threads: 1
    script:
        "../scripts/correlate_scene.py"
