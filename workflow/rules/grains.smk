# Every grain of every packing (issue 16): run files → <scene>/grains.nc.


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
