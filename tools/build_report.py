"""Build results/<study>/report.html (run.sh's last step; by hand: `.venv/bin/python tools/build_report.py
--configfile config/smoke.yaml`, with run.sh's arguments). Two faults a cluster run meets that it guards against:
- a full disk or a file-size limit mid-write: Snakemake writes the report itself, in place, so it
  writes a temporary beside report.html (.report.html.tmp-<pid>.html) that becomes report.html only
  when complete (atomic_path); a failed write leaves the previous report.html, or none, and the error
  says "disk full" naming the file;
- a run still working in the directory: `snakemake --report` neither takes nor checks Snakemake's
  lock (Snakemake 9: Workflow.create_report), so it would read a study's outputs while they are
  being written. Refused here, naming the lock, before Snakemake starts.
"""

import argparse
import os
import subprocess
import sys
from pathlib import Path

from results_dir import study_of  # tools/results_dir.py, beside this script

from granular.checkout import yade_module
from granular.io.outputs import atomic_path

REPO = Path(__file__).resolve().parents[1]
DiskFull, DISK_FULL_ERRNOS = yade_module("runfile").DiskFull, yade_module("runfile").DISK_FULL_ERRNOS

PREFIX = "tools/build_report.py"


def workdir_of(args):
    """The working directory these Snakemake arguments give (--directory/-d), default the current one."""
    parser = argparse.ArgumentParser(add_help=False, allow_abbrev=False)
    parser.add_argument("--directory", "-d", default=".")
    known, _ = parser.parse_known_args(args)
    return Path(known.directory).resolve()


def locks_of(workdir):
    """The lock files a running Snakemake holds in `workdir` (.snakemake/locks/)."""
    folder = workdir / ".snakemake" / "locks"
    return sorted(folder.iterdir()) if folder.is_dir() else []


def build(args, snakemake=str(REPO / ".venv" / "bin" / "snakemake")):
    workdir = workdir_of(args)
    report = workdir / "results" / study_of(args) / "report.html"
    locks = locks_of(workdir)
    if locks:
        sys.exit(
            f"{PREFIX}: a run works in {workdir} and holds its lock, {locks[0]}: the report would read "
            "outputs it is still writing. Wait for it to end and build the report again (if no run "
            "works there, ./run.sh lifts a lock a stopped run left)"
        )
    command = [snakemake, "--profile", str(REPO / "profiles" / "workstation"), *args]
    with atomic_path(report, suffix=".html") as tmp:
        proc = subprocess.run([*command, "--report", tmp], stderr=subprocess.PIPE, text=True)
        sys.stderr.write(proc.stderr)
        if proc.returncode != 0:
            for code in DISK_FULL_ERRNOS:
                if os.strerror(code) in proc.stderr:
                    raise OSError(code, f"snakemake --report failed writing {tmp}")
            raise subprocess.CalledProcessError(proc.returncode, command)
    return report


if __name__ == "__main__":
    os.chdir(REPO)
    try:
        build(sys.argv[1:])
    except DiskFull as err:
        sys.exit(f"{PREFIX}: {err}")
    except subprocess.CalledProcessError as err:
        sys.exit(f"{PREFIX}: snakemake --report failed ({err.returncode}); report.html not written")
