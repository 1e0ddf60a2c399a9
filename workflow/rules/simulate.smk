# Simulate: the scene's physics → results/<study>/<scene>/scene.json → one YADE run file per seed;
# Case 2 in two jobs that meet at the deposited packing, shared by the scenes of one deposition
# (scenes.smk).
wildcard_constraints:
    deposition="[0-9a-f]{16}",


rule scene_config:
    output:
        study_path("{scene}/scene.json"),
    log:
        study_path("{scene}/logs/scene_config.log"),
    params:
        simulation=lambda w: scene_simulation(w.scene),
        name=lambda w: w.scene,
    # a priority is not inherited upstream: without its own, this seconds-long job would wait behind
    # every higher-priority simulate job of the other scenes, and with it the scene's packings
    priority: lambda w: simulate_resource(w.scene, "runtime_minutes") + 1
    script:
        "../scripts/write_scene_config.py"


# The deposition of the Case 2 scenes that share it (scenes.smk); its name is its hash.
rule deposition_config:
    output:
        study_path("deposits/{deposition}/deposition.json"),
    log:
        study_path("deposits/{deposition}/logs/deposition_config.log"),
    params:
        simulation=lambda w: DEPOSITIONS[w.deposition],
        name=lambda w: f"deposition_{w.deposition}",
    # above its deposits (see scene_config): the longest jobs of the run must not start last
    priority: lambda w: deposition_resource(w.deposition, "runtime_minutes") + 2
    script:
        "../scripts/write_scene_config.py"


# One deposited packing (YADE's saved simulation, yade/deposit.py) per deposition and seed (temporary
# with yade.keep_deposits false: deleted once every scene that shares it has run); its status says whether the
# deposition failed (a guard, not converged), so that those scenes record the run as failed.
rule deposit:
    input:
        config=study_path("deposits/{deposition}/deposition.json"),
        scene=scene_script(),
    output:
        state=deposit_output(study_path("deposits/{deposition}/{seed}.yade.gz")),
        status=study_path("deposits/{deposition}/{seed}.json"),
    log:
        study_path("deposits/{deposition}/logs/{seed}.log"),
    benchmark:
        study_path("deposits/{deposition}/benchmarks/{seed}.tsv")
    priority: lambda w: deposition_resource(w.deposition, "runtime_minutes") + 1
    retries: config["yade"]["retries"]
    threads: 1
    resources:
        runtime=lambda w: deposition_resource(w.deposition, "runtime_minutes"),
        mem_mb=lambda w: deposition_resource(w.deposition, "mem_mb"),
    script:
        "../scripts/run_scene.py"


# No params: the scene (scene.json) and the seed are the run's whole identity. How YADE is started
# and how often it prints (config `yade:`) are read by run_scene.py from the config, because a
# params change reruns the job and none of them changes a packing.
rule simulate:
    input:
        unpack(simulate_inputs),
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


# A run that also takes snapshots (config scenes.<scene>.snapshots, yade/snapshots.py): the same job,
# which also writes the frames beside the run file, for the (scene, seed) pairs that ask for them
# only (snapshot_scene); every other run file is simulate's. Turning snapshots on for a seed reruns
# that packing alone (its snapshot file is missing), since a run cannot take them afterwards.
if snapshot_scene():

    use rule simulate as simulate_snapshots with:
        output:
            run=study_path(f"{snapshot_scene()}/runs/{{seed}}.npz"),
            snapshots=study_path(f"{snapshot_scene()}/snapshots/{{seed}}.npz"),
        log:
            study_path(f"{snapshot_scene()}/logs/simulate/{{seed}}.log"),
        benchmark:
            simulate_benchmark_file(snapshot_scene(), "{seed}")

    ruleorder: simulate_snapshots > simulate
