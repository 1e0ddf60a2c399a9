# Simulation: the scene's physics → results/<study>/<scene>/scene.json → one YADE run file per seed.


rule scene_config:
    output:
        study_path("{scene}/scene.json"),
    log:
        study_path("{scene}/logs/scene_config.log"),
    params:
        simulation=lambda w: scene_simulation(w.scene),
    script:
        "../scripts/write_scene_config.py"


# No params: the scene (scene.json) and the seed are the run's whole identity. How YADE is started
# and how often it prints (config `yade:`) are read by run_scene.py from the config, because a
# params change reruns the job and none of them changes a packing.
rule simulate:
    input:
        config=study_path("{scene}/scene.json"),
        scene=scene_script(),
    output:
        run=study_path("{scene}/runs/{seed}.npz"),
    log:
        study_path("{scene}/logs/simulate/{seed}.log"),
    benchmark:
        simulate_benchmark_file("{scene}", "{seed}")
    # longest jobs first (their time limit is the estimate), so a long Case 2 packing does not start
    # last and leave the other cores idle at the end
    priority: lambda w: simulate_resource(w.scene, "runtime_minutes")
    retries: config["yade"]["retries"]
    threads: 1
    resources:
        runtime=lambda w: simulate_resource(w.scene, "runtime_minutes"),
        mem_mb=lambda w: simulate_resource(w.scene, "mem_mb"),
    script:
        "../scripts/run_scene.py"
