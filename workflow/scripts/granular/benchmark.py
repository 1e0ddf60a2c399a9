"""The Snakemake benchmark of a simulate job: the only timing a failed run has (its run file has none)."""
import csv
import math
from pathlib import Path


def simulate_benchmark(scene_dir, seed):
    """{"wall_s", "cpu_s"} of <scene_dir>/benchmarks/simulate/<seed>.tsv (NaN when absent); scene_dir
    is the scene's folder results/<study>/<scene>, the one that holds its ensemble.nc."""
    path = Path(scene_dir) / "benchmarks" / "simulate" / f"{seed}.tsv"
    rows = list(csv.DictReader(path.open(), delimiter="\t")) if path.exists() else []
    if not rows:
        return {"wall_s": math.nan, "cpu_s": math.nan}
    return {"wall_s": float(rows[-1]["s"]), "cpu_s": float(rows[-1]["cpu_time"])}
