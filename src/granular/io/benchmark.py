"""The Snakemake benchmark of a simulate job: the only timing a failed run has (its run file has none)."""

import csv
import math
from pathlib import Path


def read_benchmark(path):
    """{"wall_s", "cpu_s"} of a Snakemake benchmark file (its last repeat; NaN when it is empty)."""
    with Path(path).open() as f:
        rows = list(csv.DictReader(f, delimiter="\t"))
    if not rows:
        return {"wall_s": math.nan, "cpu_s": math.nan}
    return {"wall_s": float(rows[-1]["s"]), "cpu_s": float(rows[-1]["cpu_time"])}
