"""Write the run file of yade/FORMAT.md (stdlib + numpy only; read by src/granular)."""

import contextlib
import errno
import glob
import hashlib
import json
import os

import numpy as np

FORMAT_VERSION = 3
# one row per real contact (grain-grain and grain-boundary), FORMAT.md "Contacts"
CONTACT_ARRAYS = ("contact_id", "contact_point", "contact_normal_force", "contact_shear_force")
# arrays of the packing before the load (Case 2 only), stored as "preload_<name>"
PRELOAD_ARRAYS = ("x", "h", "stress", "n_contacts", "velocity") + CONTACT_ARRAYS


# A file being written is a temporary next to its target, named after it and the writing process:
# .<name>.tmp-<pid> (e.g. runs/.5.npz.tmp-4711). A kill (SIGKILL runs no cleanup) can leave one
# behind; its name ends in neither the target's suffix nor any other output's, so no glob for run
# files (*.npz) or outputs matches it, and the next writer of the same target removes it
# (remove_stale_temporaries). The workflow's own outputs use the same names (src/granular/io/outputs.py).
TEMPORARY_MARK = ".tmp-"


def machine():
    """What a trajectory depends on beyond (config, seed, YADE version): a many-body trajectory
    amplifies the last bit of a floating-point difference, and another CPU or C library (libm) can
    give one (the same seed took 133 200 deposition steps on one machine and 190 200 on another).
    A rerun on one machine is bit-identical; runs with equal `machine` may be compared bit for bit."""
    import platform

    model = ""
    try:
        with open("/proc/cpuinfo") as handle:
            model = next((line.split(":", 1)[1].strip() for line in handle if line.startswith("model name")), "")
    except OSError:
        pass
    libc, libc_version = platform.libc_ver()
    return {
        "arch": platform.machine(),
        "cpu": model,
        "libc": f"{libc} {libc_version}".strip(),
        "kernel": platform.release(),
        "hostname": platform.node(),
    }


def temporary_path(path, pid=None):
    """The temporary file a process writes `path` through: <dir>/.<name>.tmp-<pid>."""
    directory, name = os.path.split(os.fspath(path))
    return os.path.join(directory, f".{name}{TEMPORARY_MARK}{os.getpid() if pid is None else pid}")


def remove_stale_temporaries(path):
    """Remove the temporaries of `path` that earlier (killed) writers left; returns their paths.
    Call it before writing `path`, when no other writer of `path` can be running."""
    stale = glob.glob(glob.escape(temporary_path(path, pid="")) + "*")
    for tmp in stale:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
    return stale


# A write that fails for want of space: a full disk, a quota, a file-size limit (RLIMIT_FSIZE)
DISK_FULL_ERRNOS = (errno.ENOSPC, errno.EDQUOT, errno.EFBIG)


class DiskFull(OSError):
    """A write failed for want of space; the message names the file (atomic_path)."""


def _no_space_left(tmp):
    """Whether the file system of `tmp` has no block left (a writer whose error lost the errno, such
    as the netCDF library or VTK's writers, failed on a full disk)."""
    try:
        return os.statvfs(os.path.dirname(os.path.abspath(tmp))).f_bavail == 0
    except OSError:
        return False


@contextlib.contextmanager
def atomic_path(path, suffix=""):
    """`with atomic_path(path) as tmp:` write the file `tmp` (temporary_path, + `suffix` for a
    writer that picks its format by the file's ending), which becomes `path` (os.replace) when the
    block ends without an error and is removed when it raises. Stale temporaries of `path` are
    removed first. A write that fails on a full disk or a file-size limit raises DiskFull, whose
    message names `path` and the errno, with nothing left under either name."""
    remove_stale_temporaries(path)
    tmp = temporary_path(path) + suffix
    try:
        yield tmp
        os.replace(tmp, path)
    except BaseException as err:
        full = isinstance(err, Exception) and not isinstance(err, DiskFull) and _no_space_left(tmp)
        if os.path.exists(tmp):
            os.unlink(tmp)
        code = getattr(err, "errno", None) if isinstance(err, OSError) else None
        if (code in DISK_FULL_ERRNOS and not isinstance(err, DiskFull)) or full:
            code = code if code in DISK_FULL_ERRNOS else errno.ENOSPC
            raise DiskFull(
                code, f"disk full: {path} not written ({os.strerror(code)}; {err}); free space and run again"
            ) from err
        raise


def config_hash(raw_config):
    """sha256 of the canonical JSON (sorted keys, no whitespace) of the scene config as given."""
    text = json.dumps(raw_config, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def _state_arrays(
    x, h, stress, n_contacts, velocity, contact_id, contact_point, contact_normal_force, contact_shear_force
):
    return dict(
        x=np.asarray(x, dtype=np.float64),
        h=np.asarray(h, dtype=np.float64),
        stress=np.asarray(stress, dtype=np.float64).reshape(-1, 2, 2),
        n_contacts=np.asarray(n_contacts, dtype=np.int32),
        velocity=np.asarray(velocity, dtype=np.float64).reshape(-1, 2),
        contact_id=np.asarray(contact_id, dtype=np.int64).reshape(-1, 2),
        contact_point=np.asarray(contact_point, dtype=np.float64).reshape(-1, 2),
        contact_normal_force=np.asarray(contact_normal_force, dtype=np.float64).reshape(-1, 2),
        contact_shear_force=np.asarray(contact_shear_force, dtype=np.float64).reshape(-1, 2),
    )


def write_run(path, meta, id, r, preload=None, **state):
    """Write atomically (atomic_path). `state`: x, h, stress, n_contacts, velocity and the
    CONTACT_ARRAYS;
    `preload`: the PRELOAD_ARRAYS of the packing before the load (Case 2), written as
    preload_<name>."""
    meta = dict(meta, format_version=FORMAT_VERSION)
    arrays = dict(id=np.asarray(id, dtype=np.int64), r=np.asarray(r, dtype=np.float64), **_state_arrays(**state))
    if preload:
        arrays.update({f"preload_{k}": v for k, v in _state_arrays(**preload).items()})
    with atomic_path(path) as tmp, open(tmp, "wb") as handle:
        np.savez(handle, meta=np.array(json.dumps(meta, sort_keys=True)), **arrays)
