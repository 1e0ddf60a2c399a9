"""Helpers of the fault tests (test_kills, test_failed_runs, test_isolation): run files compared
bit for bit, the process tree a run leaves, the ports it listens on, and a pause inside a run file's write."""

import json
import os
import re
from pathlib import Path

import numpy as np

from workflow_util import (
    REPO,
    group_members,
    wait_until,
)

SEED_FILE = re.compile(r"^\d+\.npz$")


def run_files(directory):
    return {p.name: p.stat().st_mtime_ns for p in directory.glob("*.npz") if SEED_FILE.match(p.name)}


def same_run(path, reference):
    """Bit-identical arrays (dtype included) and header, except the header's timing."""
    with np.load(path, allow_pickle=False) as got, np.load(reference, allow_pickle=False) as want:
        if got.files != want.files:
            return False
        for name in want.files:
            if name != "meta" and not (got[name].dtype == want[name].dtype and np.array_equal(got[name], want[name])):
                return False
        metas = [json.loads(str(f["meta"][()])) for f in (got, want)]
    for meta in metas:
        meta.pop("timing", None)
    return metas[0] == metas[1]


def process_identity(pid):
    """(start time, command line) of a live (not zombie) process, else None: a pid reused by another
    process has another start time."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        argv = Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
    except OSError:
        return None
    return None if fields[0] in ("Z", "X") else (fields[19], argv)


def survivors_of(tree, pgid, timeout=120):
    """The processes of `tree` ({pid: process_identity}) or of process group `pgid` still alive
    after waiting up to `timeout` s for them to end."""

    def alive():
        return {pid: i for pid, i in tree.items() if i and process_identity(pid) == i} | {
            pid: process_identity(pid) for pid in group_members(pgid)
        }

    wait_until(lambda: not alive(), timeout, interval=0.1)
    return alive()


PAUSE_HOOK = REPO / "tests" / "pause_write"  # sitecustomize.py: a pause inside numpy.savez


def pause_write_env(directory, claim, release=None):
    """The environment under which the first numpy.savez into `directory` pauses with its file open
    and writes "<path of that file>\n<pid>\n" to `claim` (tests/pause_write/sitecustomize.py)."""
    env = dict(os.environ, PAUSE_WRITE_IN=str(directory), PAUSE_WRITE_CLAIM=str(claim))
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(PAUSE_HOOK), os.environ.get("PYTHONPATH")]))
    if release:
        env["PAUSE_WRITE_RELEASE"] = str(release)
    return env


def open_by(pid, path):
    """Whether process `pid` has `path` open."""
    try:
        return any(os.readlink(fd) == str(path) for fd in Path(f"/proc/{pid}/fd").iterdir())
    except OSError:
        return False


def listening_inodes():
    """Socket inodes in TCP LISTEN state in this (the host's) network namespace."""
    inodes = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        for line in open(table).read().splitlines()[1:]:
            fields = line.split()
            if fields[3] == "0A":  # TCP_LISTEN
                inodes.add((fields[9], int(fields[1].rsplit(":", 1)[1], 16)))
    return inodes


def descendants(root):
    children = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        children.setdefault(int(fields[1]), []).append(int(stat.parent.name))
    found, todo = set(), [root]
    while todo:
        pid = todo.pop()
        found.add(pid)
        todo += children.get(pid, [])
    return found


def listening_ports_of(root):
    """Host-namespace ports on which `root` or its descendants listen."""
    listening = dict(listening_inodes())
    ports = set()
    for pid in descendants(root):
        for fd in Path(f"/proc/{pid}/fd").glob("*") if Path(f"/proc/{pid}/fd").exists() else []:
            try:
                target = os.readlink(fd)
            except OSError:
                continue
            if target.startswith("socket:[") and target[8:-1] in listening:
                ports.add(listening[target[8:-1]])
    return ports


def yade_scene_under(root):
    """Whether `root` or one of its descendants runs yade/scene.py (not any YADE on the machine: other
    jobs' and other tests' YADE processes are not ours)."""
    for pid in descendants(root):
        try:
            argv = Path(f"/proc/{pid}/cmdline").read_bytes().split(b"\0")
        except OSError:
            continue
        if any(arg.endswith(b"yade/scene.py") for arg in argv):
            return True
    return False
