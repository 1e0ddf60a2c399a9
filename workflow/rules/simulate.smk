rule scene_config:
    output:
        study_path("{scene}/scene.json"),
    log:
        study_path("{scene}/logs/scene_config.log"),
    params:
        simulation=lambda w: scene_simulation(w.scene),
    script:
        "../scripts/write_scene_config.py"


rule simulate:
    input:
        config=study_path("{scene}/scene.json"),
        scene=scene_script(),
    output:
        run=study_path("{scene}/runs/{seed}.npz"),
    log:
        study_path("{scene}/logs/simulate/{seed}.log"),
    benchmark:
        study_path("{scene}/benchmarks/simulate/{seed}.tsv")
    params:
        yade=config["yade"]["executable"],
        isolate_network=config["yade"]["isolate_network"],
        scene_script=lambda w, input: input.scene,
    threads: 1
    # longest jobs first (their time limit is the estimate), so a long Case 2 packing does not start
    # last and leave the other cores idle at the end
    priority: lambda w: simulate_resource(w.scene, "runtime_minutes")
    resources:
        runtime=lambda w: simulate_resource(w.scene, "runtime_minutes"),
        mem_mb=lambda w: simulate_resource(w.scene, "mem_mb"),
    retries: config["yade"]["retries"]
    script:
        "../scripts/run_scene.py"
