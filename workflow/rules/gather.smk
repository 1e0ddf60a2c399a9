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
