"""Read the run files that yade/scene.py writes (format: yade/FORMAT.md)."""

import json
import zipfile
from dataclasses import dataclass

import numpy as np

FORMAT_VERSION = 2
GRAIN_ARRAYS = ("id", "x", "h", "r", "stress", "n_contacts")
PRELOAD_ARRAYS = ("x", "h", "stress", "n_contacts")  # stored as preload_<name> (Case 2)


class RunFileError(ValueError):
    """A run file that cannot be read: the message names the file and what is wrong."""


@dataclass
class Run:
    meta: dict
    id: np.ndarray
    x: np.ndarray
    h: np.ndarray
    r: np.ndarray
    stress: np.ndarray  # (N, 2, 2) extensive stress, J/m, compression positive
    n_contacts: np.ndarray
    preload: "Run | None" = None  # the packing before the load (Case 2); None in Case 1

    @property
    def ok(self):
        return self.meta.get("status") == "ok"

    @property
    def unloaded(self):
        """The packing before any surface load: `preload` in Case 2, the run itself in Case 1."""
        return self.preload if self.preload is not None else self


def read_run(path):
    """Load and check one run file; raise RunFileError naming `path` on any defect."""
    try:
        with np.load(path, allow_pickle=False) as data:
            names = ("meta",) + GRAIN_ARRAYS + tuple(f"preload_{k}" for k in PRELOAD_ARRAYS)
            arrays = {name: data[name] for name in names if name in data}
    except (OSError, ValueError, zipfile.BadZipFile, EOFError, KeyError) as err:
        raise RunFileError(f"{path}: not a readable run file ({type(err).__name__}: {err})") from err
    if "meta" not in arrays:
        raise RunFileError(f"{path}: no 'meta' entry")
    try:
        meta = json.loads(str(arrays.pop("meta")))
    except json.JSONDecodeError as err:
        raise RunFileError(f"{path}: 'meta' is not JSON ({err})") from err
    if meta.get("format_version") != FORMAT_VERSION:
        hint = (
            " (version 1 predates the pre-load state of Case 2, yade/FORMAT.md: rerun the scene, e.g. "
            "delete the file or use snakemake --forcerun simulate)"
            if meta.get("format_version") == 1
            else ""
        )
        raise RunFileError(
            f"{path}: format_version {meta.get('format_version')!r}, this reader needs {FORMAT_VERSION}{hint}"
        )
    preload = {k: arrays.pop(f"preload_{k}") for k in PRELOAD_ARRAYS if f"preload_{k}" in arrays}
    missing = [name for name in GRAIN_ARRAYS if name not in arrays]
    if missing:
        raise RunFileError(f"{path}: missing arrays {missing}")
    n = len(arrays["id"])
    if arrays["stress"].shape != (n, 2, 2):
        raise RunFileError(f"{path}: stress has shape {arrays['stress'].shape}, expected ({n}, 2, 2)")
    for name in GRAIN_ARRAYS:
        if len(arrays[name]) != n:
            raise RunFileError(f"{path}: array {name!r} has {len(arrays[name])} rows, 'id' has {n}")
        if arrays[name].dtype.kind == "f" and not np.all(np.isfinite(arrays[name])):
            raise RunFileError(f"{path}: array {name!r} holds NaN or inf")
    if meta.get("status") == "ok" and n == 0:
        raise RunFileError(f"{path}: status ok but no grains")
    run = Run(meta=meta, **arrays)
    if preload or meta.get("preload") is not None:
        run.preload = _preload(path, run, preload)
    return run


def _preload(path, run, arrays):
    """The pre-load packing as a Run (same grains, ids and radii; meta = the run's `preload` entry)."""
    missing = [f"preload_{k}" for k in PRELOAD_ARRAYS if k not in arrays]
    if missing or not isinstance(run.meta.get("preload"), dict):
        raise RunFileError(f"{path}: incomplete pre-load state (missing {missing or ['meta preload']})")
    n = len(run.id)
    if arrays["stress"].shape != (n, 2, 2) or any(len(v) != n for v in arrays.values()):
        raise RunFileError(f"{path}: pre-load arrays do not have one row per grain ({n})")
    if not all(np.all(np.isfinite(v)) for v in arrays.values() if v.dtype.kind == "f"):
        raise RunFileError(f"{path}: pre-load arrays hold NaN or inf")
    meta = dict(run.meta, **run.meta["preload"])
    meta.pop("footing", None)
    return Run(meta=meta, id=run.id, r=run.r, **arrays)


def write_failed_run(path, meta):
    """The workflow's record of a run the scene refused to finish (guard or not converged)."""
    empty = np.zeros(0)
    np.savez(
        path,
        meta=np.array(json.dumps(meta, sort_keys=True)),
        id=np.zeros(0, dtype=np.int64),
        x=empty,
        h=empty,
        r=empty,
        stress=np.zeros((0, 2, 2)),
        n_contacts=np.zeros(0, dtype=np.int32),
    )
