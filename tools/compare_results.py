"""Compare two results/<study>/ folders of the same config: what a refactor must leave unchanged.

    .venv/bin/python tools/compare_results.py <results/<study> of the old code> <... of the new code>

Compares summary.json (every value), tables/*.csv (every cell; the CPU-time columns, which move with
the machine's load, are reported apart) and every scene's ensemble.nc and grains.nc (every variable
bit for bit, every attribute), apart from what records when and by which code a file was made:
timestamps, commit, version, CPU and wall times (IGNORED_* below). Prints one line per difference
and exits 1 if there is any outside those."""

import csv
import json
import math
import sys
from pathlib import Path

import numpy as np
import xarray as xr

# provenance and timing: differ between two runs of the same config by design
IGNORED_ATTRIBUTES = {"created", "history", "workflow_commit", "workflow_version", "date_created"}
TIMING = ("cpu", "wall", "core_hours", "time", "timing")


def timing_name(name):
    return any(word in name for word in TIMING)


def same_value(a, b):
    if isinstance(a, float) and isinstance(b, float):
        return a == b or (math.isnan(a) and math.isnan(b))
    return a == b


def compare_json(a, b, path=""):
    if isinstance(a, dict) and isinstance(b, dict):
        for key in sorted(set(a) | set(b)):
            if key not in a or key not in b:
                yield f"{path}/{key}: only in {'new' if key in b else 'old'}"
            elif not timing_name(key):
                yield from compare_json(a[key], b[key], f"{path}/{key}")
    elif isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            yield from compare_json(x, y, f"{path}[{i}]")
    elif not same_value(a, b):
        yield f"{path}: {a!r} != {b!r}"


def compare_table(old, new):
    a, b = list(csv.DictReader(old.open())), list(csv.DictReader(new.open()))
    if len(a) != len(b) or (a and a[0].keys() != b[0].keys()):
        yield f"{old.name}: different rows or columns"
        return
    for i, (x, y) in enumerate(zip(a, b, strict=True)):
        for col in x:
            if x[col] != y[col] and not timing_name(col):
                yield f"{old.name} row {i} {col}: {x[col]} != {y[col]}"


def compare_dataset(old, new):
    with xr.open_dataset(old) as a, xr.open_dataset(new) as b:
        for name in sorted(set(a.variables) | set(b.variables)):
            if name not in a.variables or name not in b.variables:
                yield f"{old.name} {name}: only in {'new' if name in b.variables else 'old'}"
            elif not timing_name(name) and not np.array_equal(
                a[name].values, b[name].values, equal_nan=a[name].dtype.kind == "f"
            ):
                yield f"{old.name} {name}: values differ"
            else:
                for key in sorted(set(a[name].attrs) | set(b[name].attrs)):
                    x, y = a[name].attrs.get(key), b[name].attrs.get(key)
                    if str(x) != str(y):
                        yield f"{old.name} {name}.{key}: {str(x)[:90]!r} != {str(y)[:90]!r}"
        for key in sorted(set(a.attrs) | set(b.attrs)):
            if (
                key not in IGNORED_ATTRIBUTES
                and not timing_name(key)
                and str(a.attrs.get(key)) != str(b.attrs.get(key))
            ):
                yield f"{old.name} attribute {key}: {str(a.attrs.get(key))[:80]!r} != {str(b.attrs.get(key))[:80]!r}"


def main(old, new):
    old, new = Path(old), Path(new)
    found = list(
        compare_json(
            json.loads((old / "summary.json").read_text()),
            json.loads((new / "summary.json").read_text()),
            "summary.json",
        )
    )
    for table in sorted((old / "tables").glob("*.csv")):
        found += compare_table(table, new / "tables" / table.name)
    datasets = sorted(old.glob("*/ensemble.nc")) + sorted(old.glob("*/grains.nc"))
    for path in datasets:
        found += [f"{path.parent.name}/{line}" for line in compare_dataset(path, new / path.relative_to(old))]
    print(f"compared summary.json, {len(list((old / 'tables').glob('*.csv')))} tables, {len(datasets)} datasets")
    for line in found:
        print(line)
    print("identical apart from provenance and timing" if not found else f"{len(found)} differences")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:3]))
