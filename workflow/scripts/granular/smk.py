"""Shared start of the analysis scripts run by Snakemake `script:` directives."""
import json
import logging
import sys

import numpy as np


def start(sm):
    """Send warnings, logging and uncaught errors of the script to its log file."""
    log = open(sm.log[0], "w")
    sys.stderr = log
    logging.basicConfig(stream=log, level=logging.INFO, format="%(asctime)s %(message)s", force=True)
    logging.captureWarnings(True)
    return logging.getLogger(sm.rule)


def _default(o):
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def write_json(obj, path):
    """JSON with NaN written as null (strict JSON, readable by any client)."""
    with open(path, "w") as f:
        json.dump(nan_to_none(obj), f, indent=1, default=_default, allow_nan=False)


def nan_to_none(o):
    """o with every non-finite float replaced by None (JSON has no NaN: it becomes null)."""
    if isinstance(o, dict):
        return {k: nan_to_none(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [nan_to_none(v) for v in o]
    if isinstance(o, (float, np.floating)) and not np.isfinite(o):
        return None
    return o
