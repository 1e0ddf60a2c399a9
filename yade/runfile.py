"""Write the run file of yade/FORMAT.md (stdlib + numpy only; read by workflow/scripts/granular)."""

import hashlib
import json
import os
import tempfile

import numpy as np

FORMAT_VERSION = 2
# per-grain arrays of the packing before the load (Case 2 only), stored as "preload_<name>"
PRELOAD_ARRAYS = ("x", "h", "stress", "n_contacts")


def config_hash(raw_config):
    """sha256 of the canonical JSON (sorted keys, no whitespace) of the scene config as given."""
    text = json.dumps(raw_config, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def _grain_arrays(x, h, stress, n_contacts):
    return dict(
        x=np.asarray(x, dtype=np.float64),
        h=np.asarray(h, dtype=np.float64),
        stress=np.asarray(stress, dtype=np.float64).reshape(-1, 2, 2),
        n_contacts=np.asarray(n_contacts, dtype=np.int32),
    )


def write_run(path, meta, id, x, h, r, stress, n_contacts, preload=None):
    """Write atomically: temp file in the target directory, then os.replace. `preload`: the
    PRELOAD_ARRAYS of the packing before the load (Case 2), written as preload_<name>."""
    meta = dict(meta, format_version=FORMAT_VERSION)
    arrays = dict(
        id=np.asarray(id, dtype=np.int64), r=np.asarray(r, dtype=np.float64), **_grain_arrays(x, h, stress, n_contacts)
    )
    if preload:
        arrays.update({f"preload_{k}": v for k, v in _grain_arrays(**preload).items()})
    directory = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix=".tmp-", suffix=".npz", dir=directory)
    try:
        with os.fdopen(fd, "wb") as handle:
            np.savez(handle, meta=np.array(json.dumps(meta, sort_keys=True)), **arrays)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
