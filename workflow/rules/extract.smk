rule extract:
    input:
        run="results/{scene}/runs/{seed}.npz",
    output:
        "results/{scene}/extract/{seed}.json",
    log:
        "results/{scene}/logs/extract/{seed}.log",
    benchmark:
        "results/{scene}/benchmarks/extract/{seed}.tsv"
    params:
        measurement=lambda w: scene_measurement(w.scene),
        simulation=lambda w: scene_simulation(w.scene),
    threads: 1
    script:
        "../scripts/extract.py"
