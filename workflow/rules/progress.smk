# The plan the console progress reads (src/granular/io/progress/, started by run.sh beside
# Snakemake): every packing job of the study, written when a run starts (onstart: not on a dry run,
# nor when there is nothing to do), so that the watcher knows the CPU still ahead, not only what runs.
import time

from granular.io.outputs import write_json

PROGRESS_PLAN = "progress_plan.json"  # results/<study>/progress_plan.json


def progress_plan():
    """{"written": epoch s, "jobs": [...]}: one entry per simulate job (every seed of every scene; an
    adaptive scene's first batch, its later batches are found by their logs) and per deposit job (every
    seed of a deposition's scenes). Paths are relative to results/<study>/."""
    jobs = []
    deposit_seeds = {}
    for scene in SCENES:
        seeds = first_batch(scene)
        for seed in seeds:
            jobs.append(
                {
                    "job": "simulate",
                    "kind": scene,
                    "seed": seed,
                    "log": f"{scene}/logs/simulate/{seed}.log",
                    "benchmark": f"{scene}/benchmarks/simulate/{seed}.tsv",
                    "n_particles": scene_simulation(scene)["n_particles"],
                    # what the job runs, for the watcher's prior cost per grain (progress/study_line.py, PRIOR_CPU_S_PER_GRAIN)
                    "cost_class": "footing" if scene_deposition(scene) is not None else "packing",
                }
            )
        if scene_deposition(scene) is not None:
            deposit_seeds.setdefault(scene_deposition(scene), set()).update(seeds)
    for deposition, seeds in sorted(deposit_seeds.items()):
        for seed in sorted(seeds):
            jobs.append(
                {
                    "job": "deposit",
                    "kind": f"deposition {deposition[:8]}",
                    "seed": seed,
                    "log": f"deposits/{deposition}/logs/{seed}.log",
                    "benchmark": f"deposits/{deposition}/benchmarks/{seed}.tsv",
                    "n_particles": DEPOSITIONS[deposition]["n_particles"],
                    "cost_class": "deposit",
                }
            )
    return {"written": time.time(), "jobs": jobs}


onstart:
    os.makedirs(results_dir(), exist_ok=True)
    write_json(progress_plan(), study_path(PROGRESS_PLAN))
