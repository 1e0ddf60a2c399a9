"""Rule failed_runs: every scene's failed runs (seed, cause) in one table for the report."""
import csv

sm = snakemake  # noqa: F821
with open(sm.output[0], "w", newline="") as out:
    writer = csv.writer(out)
    writer.writerow(["scene", "seed", "cause"])
    for scene, path in zip(sm.params.scenes, sm.input):
        with open(path, newline="") as f:
            for row in csv.DictReader(f, delimiter="\t"):
                writer.writerow([scene, row["seed"], row["cause"]])
