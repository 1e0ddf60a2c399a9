"""Read the run files that yade/scene.py writes (format: yade/FORMAT.md)."""

import json
import zipfile
from dataclasses import dataclass

import numpy as np

from granular.checkout import yade_module

# The format is defined once, by its writer (yade/runfile.py, numpy only): its version, the contact
# arrays and the arrays stored as preload_<name> (Case 2).
_WRITER = yade_module("runfile")
FORMAT_VERSION = _WRITER.FORMAT_VERSION
CONTACT_ARRAYS = _WRITER.CONTACT_ARRAYS
PRELOAD_ARRAYS = _WRITER.PRELOAD_ARRAYS
READABLE_VERSIONS = (2, FORMAT_VERSION)  # 2: no contact arrays (Run.contacts is None)
GRAIN_ARRAYS = ("id", "x", "h", "r", "stress", "n_contacts")
V3_ARRAYS = ("velocity",) + CONTACT_ARRAYS  # of every recorded state, from version 3


class RunFileError(ValueError):
    """A run file that cannot be read: the message names the file and what is wrong."""


@dataclass
class Contacts:
    """One row per real contact of a state (FORMAT.md, "Contacts"): forces on body id[:, 1] by
    body id[:, 0], N/m; the force on id[:, 0] is the opposite."""

    id: np.ndarray  # (C, 2) YADE body ids: grains (Run.id) or boundaries (meta boundary_ids)
    point: np.ndarray  # (C, 2) contact point (x, h), m
    normal_force: np.ndarray  # (C, 2)
    shear_force: np.ndarray  # (C, 2)

    @property
    def force(self):
        return self.normal_force + self.shear_force

    def on_body(self, body_id):
        """Sum of the contact forces exerted on body `body_id` (N/m, (Fx, Fz))."""
        force = self.force
        return force[self.id[:, 1] == body_id].sum(axis=0) - force[self.id[:, 0] == body_id].sum(axis=0)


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
    velocity: np.ndarray | None = None  # (N, 2) m/s; None (as contacts) in a version-2 file and a failed run
    contacts: Contacts | None = None

    @property
    def ok(self):
        return self.meta.get("status") == "ok"

    def grain_rows(self, body_ids):
        """(row of each body among the grains, whether it is a grain) for YADE body ids, e.g. a
        contact column `contacts.id[:, k]`; a boundary's row is meaningless where it is False."""
        order = np.argsort(self.id)
        k = np.searchsorted(self.id, body_ids, sorter=order)
        rows = order[np.clip(k, 0, len(order) - 1)]
        return rows, self.id[rows] == body_ids

    @property
    def unloaded(self):
        """The packing before any surface load: `preload` in Case 2, the run itself in Case 1."""
        return self.preload if self.preload is not None else self


def read_run(path):
    """Load and check one run file; raise RunFileError naming `path` on any defect."""
    try:
        with np.load(path, allow_pickle=False) as data:
            names = ("meta",) + GRAIN_ARRAYS + V3_ARRAYS + tuple(f"preload_{k}" for k in PRELOAD_ARRAYS)
            arrays = {name: data[name] for name in names if name in data}
    except (OSError, ValueError, zipfile.BadZipFile, EOFError, KeyError) as err:
        raise RunFileError(f"{path}: not a readable run file ({type(err).__name__}: {err})") from err
    if "meta" not in arrays:
        raise RunFileError(f"{path}: no 'meta' entry")
    try:
        meta = json.loads(str(arrays.pop("meta")))
    except json.JSONDecodeError as err:
        raise RunFileError(f"{path}: 'meta' is not JSON ({err})") from err
    if meta.get("format_version") not in READABLE_VERSIONS:
        hint = (
            " (version 1 predates the pre-load state of Case 2, yade/FORMAT.md: rerun the scene, e.g. "
            "delete the file or use snakemake --forcerun simulate)"
            if meta.get("format_version") == 1
            else ""
        )
        raise RunFileError(
            f"{path}: format_version {meta.get('format_version')!r}, this reader reads {READABLE_VERSIONS}{hint}"
        )
    preload = {k: arrays.pop(f"preload_{k}") for k in PRELOAD_ARRAYS if f"preload_{k}" in arrays}
    extra = {k: arrays.pop(k) for k in V3_ARRAYS if k in arrays}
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
    velocity, contacts = _v3_state(path, meta, extra, n)
    run = Run(meta=meta, velocity=velocity, contacts=contacts, **arrays)
    if preload or meta.get("preload") is not None:
        run.preload = _preload(path, run, preload)
    return run


def _v3_state(path, meta, arrays, n, prefix=""):
    """(velocity, Contacts) of one state from its V3_ARRAYS; (None, None) where the file has none
    (version 2, or a failed run); RunFileError if a version-3 ok run lacks them or they are
    malformed."""
    if not arrays and (meta.get("format_version") == 2 or meta.get("status") != "ok"):
        return None, None
    missing = [prefix + k for k in V3_ARRAYS if k not in arrays]
    if missing:
        raise RunFileError(f"{path}: missing arrays {missing}")
    c = len(arrays["contact_id"])
    for name, value in arrays.items():
        rows = n if name == "velocity" else c
        if value.shape != (rows, 2):
            raise RunFileError(f"{path}: array {prefix + name!r} has shape {value.shape}, expected ({rows}, 2)")
        if value.dtype.kind == "f" and not np.all(np.isfinite(value)):
            raise RunFileError(f"{path}: array {prefix + name!r} holds NaN or inf")
    return arrays["velocity"], Contacts(*(arrays[k] for k in CONTACT_ARRAYS))


def _preload(path, run, arrays):
    """The pre-load packing as a Run (same grains, ids and radii; meta = the run's `preload` entry)."""
    extra = {k: arrays.pop(k) for k in V3_ARRAYS if k in arrays}
    grain_names = [k for k in PRELOAD_ARRAYS if k not in V3_ARRAYS]
    missing = [f"preload_{k}" for k in grain_names if k not in arrays]
    if missing or not isinstance(run.meta.get("preload"), dict):
        raise RunFileError(f"{path}: incomplete pre-load state (missing {missing or ['meta preload']})")
    n = len(run.id)
    if arrays["stress"].shape != (n, 2, 2) or any(len(v) != n for v in arrays.values()):
        raise RunFileError(f"{path}: pre-load arrays do not have one row per grain ({n})")
    if not all(np.all(np.isfinite(v)) for v in arrays.values() if v.dtype.kind == "f"):
        raise RunFileError(f"{path}: pre-load arrays hold NaN or inf")
    meta = dict(run.meta, **run.meta["preload"])
    meta.pop("footing", None)
    velocity, contacts = _v3_state(path, run.meta, extra, n, prefix="preload_")
    return Run(meta=meta, id=run.id, r=run.r, velocity=velocity, contacts=contacts, **arrays)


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
        **{name: np.zeros((0, 2), dtype=np.int64 if name == "contact_id" else np.float64) for name in V3_ARRAYS},
    )
