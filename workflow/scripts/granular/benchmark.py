"""The Snakemake benchmark of a simulate job: the only timing a failed run has (its run file has none)."""
import csv
import math
from pathlib import Path


def simulate_benchmark(scene, seed):
    """{"wall_s", "cpu_s"} of results/<scene>/benchmarks/simulate/<seed>.tsv (NaN when absent)."""
    path = Path(f"results/{scene}/benchmarks/simulate/{seed}.tsv")
    rows = list(csv.DictReader(path.open(), delimiter="\t")) if path.exists() else []
    if not rows:
        return {"wall_s": math.nan, "cpu_s": math.nan}
    return {"wall_s": float(rows[-1]["s"]), "cpu_s": float(rows[-1]["cpu_time"])}
