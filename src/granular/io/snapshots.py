"""Read the snapshot files that yade/snapshots.py writes beside a run file (format: yade/FORMAT.md,
"The snapshot file"): frames of the grains and their contacts during a run's stages."""

import json
import zipfile
from dataclasses import dataclass

import numpy as np

from granular.io.outputs import atomic_path
from granular.io.runfile import Contacts

FORMAT = "snapshots"
READABLE_VERSIONS = (1,)
FRAME_ARRAYS = ("frame_stage_group", "frame_stage", "frame_iter", "frame_time", "footing_bottom_h", "footing_force")
STATE_ARRAYS = ("x", "h", "velocity")
CONTACT_ARRAYS = ("contact_offset", "contact_id", "contact_point", "contact_normal_force", "contact_shear_force")


class SnapshotFileError(ValueError):
    """A snapshot file that cannot be read: the message names the file and what is wrong."""


@dataclass
class Frame:
    stage_group: str  # "deposition" or "footing" (yade/snapshots.py STAGES)
    stage: str  # the YADE stage it was taken in (deposition, footing, hold, …)
    iteration: int
    time: float  # simulated time, s
    x: np.ndarray
    h: np.ndarray
    velocity: np.ndarray  # (N, 2)
    contacts: Contacts
    footing_bottom_h: float  # NaN where there is no footing
    footing_force: np.ndarray  # (2,) by the grains on the footing, NaN where there is none


@dataclass
class Snapshots:
    meta: dict
    id: np.ndarray
    r: np.ndarray
    arrays: dict

    def __len__(self):
        return len(self.arrays["frame_iter"])

    def frame(self, k):
        a = self.arrays
        lo, hi = a["contact_offset"][k], a["contact_offset"][k + 1]
        contacts = Contacts(
            id=a["contact_id"][lo:hi],
            point=a["contact_point"][lo:hi],
            normal_force=a["contact_normal_force"][lo:hi],
            shear_force=a["contact_shear_force"][lo:hi],
        )
        return Frame(
            stage_group=str(a["frame_stage_group"][k]),
            stage=str(a["frame_stage"][k]),
            iteration=int(a["frame_iter"][k]),
            time=float(a["frame_time"][k]),
            x=a["x"][k],
            h=a["h"][k],
            velocity=a["velocity"][k],
            contacts=contacts,
            footing_bottom_h=float(a["footing_bottom_h"][k]),
            footing_force=a["footing_force"][k],
        )

    def frames(self, stage_group=None):
        """The frames (of one stage group, or all) in time order."""
        return [self.frame(k) for k in range(len(self)) if stage_group in (None, self.arrays["frame_stage_group"][k])]


def read_snapshots(path):
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {name: data[name] for name in data.files}
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as err:
        raise SnapshotFileError(f"{path}: not a readable snapshot file ({type(err).__name__}: {err})") from err
    if "meta" not in arrays:
        raise SnapshotFileError(f"{path}: no 'meta' entry")
    meta = json.loads(str(arrays.pop("meta")))
    if meta.get("format") != FORMAT or meta.get("format_version") not in READABLE_VERSIONS:
        raise SnapshotFileError(
            f"{path}: format {meta.get('format')!r} version {meta.get('format_version')!r}, expected "
            f"{FORMAT!r} version {', '.join(map(str, READABLE_VERSIONS))} (yade/FORMAT.md, 'Snapshots')"
        )
    if meta.get("status") == "failed":
        return Snapshots(meta, np.zeros(0, dtype=np.int64), np.zeros(0), _empty_arrays())
    missing = [k for k in ("id", "r") + FRAME_ARRAYS + STATE_ARRAYS + CONTACT_ARRAYS if k not in arrays]
    if missing:
        raise SnapshotFileError(f"{path}: missing arrays {', '.join(missing)}")
    n_frames = len(arrays["frame_iter"])
    if len(arrays["contact_offset"]) != n_frames + 1 or arrays["x"].shape != (n_frames, len(arrays["id"])):
        raise SnapshotFileError(f"{path}: {n_frames} frames but arrays of other lengths")
    return Snapshots(meta, arrays.pop("id"), arrays.pop("r"), arrays)


def _empty_arrays():
    return {
        "frame_stage_group": np.zeros(0, dtype=str),
        "frame_stage": np.zeros(0, dtype=str),
        "frame_iter": np.zeros(0, dtype=np.int64),
        "frame_time": np.zeros(0),
        "footing_bottom_h": np.zeros(0),
        "footing_force": np.zeros((0, 2)),
        "x": np.zeros((0, 0)),
        "h": np.zeros((0, 0)),
        "velocity": np.zeros((0, 0, 2)),
        "contact_offset": np.zeros(1, dtype=np.int64),
        "contact_id": np.zeros((0, 2), dtype=np.int64),
        "contact_point": np.zeros((0, 2)),
        "contact_normal_force": np.zeros((0, 2)),
        "contact_shear_force": np.zeros((0, 2)),
    }


def write_empty_snapshots(path, failed_meta):
    """The snapshot file of a failed run that took none (a deposition that failed before it): no
    frames, meta status "failed" with the failure's cause."""
    meta = {**failed_meta, "format": FORMAT, "format_version": READABLE_VERSIONS[-1], "status": "failed"}
    with atomic_path(path) as tmp, open(tmp, "wb") as f:
        np.savez(f, meta=np.array(json.dumps(meta, sort_keys=True)), **_empty_arrays())
