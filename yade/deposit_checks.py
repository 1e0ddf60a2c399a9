"""Checks of a deposit (yade/deposit.py) that need no YADE (stdlib only): whether its file is a whole
gzip stream, whether its status file is readable, and whether its writer (deposit format, YADE
version) is this one. The scene runs them before O.load (a truncated file makes YADE's O.load raise
"gzip error: iostream error", which names neither the file nor the cause); the workflow runs the
first two on the deposits it finds when it starts, so that it redoes a corrupt deposit's deposition
(workflow/rules/simulate.smk)."""

import gzip
import json
import os
import zlib

# what the scene's refusal of an unreadable deposit says (run_scene.py looks for it in YADE's log)
UNREADABLE = "not a readable deposit"


def unreadable(path):
    """Why the file at `path` cannot be a whole deposit (missing, empty, truncated, not gzip), or None.
    Reads the whole stream: gzip's end marker, CRC and length are checked at its end."""
    try:
        size = os.path.getsize(path)
    except OSError as err:
        return f"cannot be read ({err.strerror})"
    if size == 0:
        return "the file is empty"
    try:
        with gzip.open(path, "rb") as stream:
            while stream.read(1 << 22):
                pass
    except EOFError:
        return f"truncated: its gzip stream ends before its end marker ({size} bytes)"
    except (gzip.BadGzipFile, zlib.error, OSError) as err:
        return f"not a whole gzip file ({err}; {size} bytes)"
    return None


def status_problem(path):
    """Why a deposit's status file (deposits/<id>/<seed>.json) is unreadable, or None."""
    try:
        with open(path) as handle:
            status = json.load(handle)
    except OSError as err:
        return f"cannot be read ({err.strerror})"
    except ValueError as err:
        return f"not JSON ({err})"
    if not isinstance(status, dict) or status.get("status") not in ("ok", "failed"):
        return "has no status ok or failed"
    return None


def writer_problem(state, deposit_format, yade_version):
    """Why a deposit whose saved state is `state` cannot be continued by this deposit.py (format
    `deposit_format`) under this YADE (`yade_version`), or None. A deposit that records no YADE
    version (saved before 0.14 recorded it) is accepted, like one that records no machine."""
    found = state.get("format")
    if found != deposit_format:
        return (
            f"written in deposit format {found}, this yade/deposit.py reads format {deposit_format}: "
            "remove it to redo its deposition"
        )
    found = state.get("yade_version")
    if found is not None and found != yade_version:
        return (
            f"written by YADE {found}, this is YADE {yade_version}: a packing continues only under the "
            "YADE that made it (a run is a function of config, seed and YADE version); remove it to redo "
            "its deposition under this YADE"
        )
    return None


def machine_note(deposit_machine, here):
    """A line for the log when the deposit was made on another machine than `here`, else None: it is
    accepted (results agree only statistically across machines, README "What is reproducible
    where"), and the run file records both (meta machine and deposit.machine)."""
    if deposit_machine is None or deposit_machine == here:
        return None
    differ = sorted(k for k in set(deposit_machine) | set(here) if deposit_machine.get(k) != here.get(k))
    what = ", ".join(f"{k} {deposit_machine.get(k)!r} here {here.get(k)!r}" for k in differ)
    return f"made on another machine ({what}): accepted; bit-for-bit comparisons hold only between runs of one machine"
