"""Rule failed_runs: every scene's failed runs (seed, cause) in one table for the report."""

import csv

from granular.io.outputs import atomic_path
from granular.io.snakemake_job import start


def main(sm):
    log = start(sm)
    n_failed = 0
    with atomic_path(sm.output[0]) as tmp, open(tmp, "w", newline="") as out:
        writer = csv.writer(out)
        writer.writerow(["scene", "seed", "cause"])
        for scene, path in zip(sm.params.scenes, sm.input, strict=True):
            with open(path, newline="") as f:
                for row in csv.DictReader(f, delimiter="\t"):
                    writer.writerow([scene, row["seed"], row["cause"]])
                    n_failed += 1
    log.info("%d failed runs over %d scenes", n_failed, len(sm.params.scenes))


main(snakemake)
