# Extract: one run file → its measurements at the control points (<scene>/extract/<seed>.json).


rule extract:
    input:
        run=study_path("{scene}/runs/{seed}.npz"),
    output:
        study_path("{scene}/extract/{seed}.json"),
    log:
        study_path("{scene}/logs/extract/{seed}.log"),
    benchmark:
        study_path("{scene}/benchmarks/extract/{seed}.tsv")
    params:
        measurement=lambda w: scene_measurement(w.scene),
        simulation=lambda w: simulation_keys(w.scene, "mean_diameter", "density", "gravity"),
    threads: 1
    script:
        "../scripts/extract.py"
