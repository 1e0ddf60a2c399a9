"""Checkpoint decide_batch: the extracts of batches 0…k of a scene with a target →
results/<study>/<scene>/target/batch_<k>.json, stop or the next batch (granular.stats.stopping)."""

from granular.io.ensemble_dataset import read_extract
from granular.io.outputs import write_json
from granular.io.snakemake_job import start
from granular.stats import stopping


def main(sm):
    log = start(sm)
    runs = [stopping.run_record(read_extract(path)) for path in sm.input.extracts]
    decision = stopping.decide(runs, sm.params.target, sm.params.first_seed, int(sm.wildcards.batch))
    decision["scene"] = sm.wildcards.scene
    write_json(decision, sm.output[0])
    log.info(
        "%s batch %s: %d runs (%d failed), worst relative SE %s at %s %s (target %s): %s",
        sm.wildcards.scene,
        sm.wildcards.batch,
        decision["n_runs"],
        decision["n_failed"],
        decision["worst"]["relative_se"],
        decision["worst"]["point"],
        decision["worst"]["component"],
        sm.params.target["relative_se"],
        decision["reason"] if decision["stop"] else f"next batch {decision['next_batch']}",
    )


main(snakemake)
