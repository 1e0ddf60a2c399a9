"""Writing the workflow's files: strict JSON (NaN as null), tables of %.6g numbers; every output
written atomically (atomic_path), so a kill mid-write leaves no partial file under an output's name."""

import csv
import json
import math

import numpy as np

from granular.checkout import yade_module

# The scene's own atomic writer (yade/runfile.py), so that run files and the workflow's outputs share
# one naming of temporaries: <dir>/.<name>.tmp-<pid>, which no output's glob matches.
# `with atomic_path(path) as tmp:` write tmp; it becomes path at the end of the block.
_runfile = yade_module("runfile")
atomic_path = _runfile.atomic_path
remove_stale_temporaries = _runfile.remove_stale_temporaries


def _default(o):
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def write_json(obj, path):
    """JSON with NaN written as null (strict JSON, readable by any client)."""
    text = json.dumps(nan_to_none(obj), indent=1, default=_default, allow_nan=False)
    with atomic_path(path) as tmp, open(tmp, "w") as f:
        f.write(text)


def nan_to_none(o):
    """o with every non-finite float replaced by None (JSON has no NaN: it becomes null)."""
    if isinstance(o, dict):
        return {k: nan_to_none(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [nan_to_none(v) for v in o]
    if isinstance(o, (float, np.floating)) and not np.isfinite(o):
        return None
    return o


def write_table(rows, path, fieldnames=None, nan="nan"):
    """CSV of `rows` (dicts; columns `fieldnames`, default the first row's keys, a missing value
    empty): floats as %.6g, a non-finite float as `nan`."""

    def cell(v):
        if isinstance(v, float):
            return f"{v:.6g}" if math.isfinite(v) else nan
        return v

    with atomic_path(path) as tmp, open(tmp, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=fieldnames or list(rows[0]), restval="")
        writer.writeheader()
        writer.writerows({k: cell(v) for k, v in row.items()} for row in rows)


def write_frame(frame, path):
    """A pandas DataFrame as CSV (no index), atomically."""
    with atomic_path(path) as tmp:
        frame.to_csv(tmp, index=False)


def with_interval(column, value, interval, unit=""):
    """A table's value and its interval as three columns, in order: <column><unit>,
    <column>_lo<unit>, <column>_hi<unit> (unit: a suffix such as "_D" that every column keeps)."""
    lo, hi = interval
    return {f"{column}{unit}": value, f"{column}_lo{unit}": lo, f"{column}_hi{unit}": hi}
