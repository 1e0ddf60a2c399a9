rule gather:
    input:
        extracts=scene_extracts,
    output:
        ensemble="results/{scene}/ensemble.nc",
        failed="results/{scene}/failed_runs.tsv",
    log:
        "results/{scene}/logs/gather.log",
    benchmark:
        "results/{scene}/benchmarks/gather.tsv"
    params:
        simulation=lambda w: scene_simulation(w.scene),
        measurement=lambda w: scene_measurement(w.scene),
        case=lambda w: scene_case(w.scene),
    threads: 1
    script:
        "../scripts/gather.py"
