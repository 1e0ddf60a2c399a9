"""Two runs on one results tree (one of the faults a cluster run meets): while a first ./run.sh
works in a directory, a second ./run.sh, or a report built there (tools/build_report.py, run.sh's
last step), stops at once, before any job or report, with a message that names the lock and says
what to do; the first run goes on untouched. A real second process. (`snakemake --report` by hand
neither takes nor checks the lock.)"""

import os
import signal
import subprocess
import sys
import time

import pytest

from fault_util import yade_scene_under
from workflow_util import REPO, study_config, wait_until, write_config

pytestmark = pytest.mark.slow  # real ./run.sh and YADE (tests/README.md: not in the quick tier)


@pytest.fixture(scope="module")
def first_run(tmp_path_factory):
    """(first ./run.sh's process, its command line, its working directory), YADE running under it."""
    tmp_path = tmp_path_factory.mktemp("two_runs")
    configfile = write_config(tmp_path / "two.yaml", study_config("two_runs", 300, seeds=4))
    work = tmp_path / "work"
    command = [str(REPO / "run.sh"), "--configfile", str(configfile), "--directory", str(work)]
    with open(tmp_path / "first.log", "w") as log:
        first = subprocess.Popen(command, start_new_session=True, stdout=log, stderr=subprocess.STDOUT)
    try:
        assert wait_until(lambda: first.poll() is None and yade_scene_under(first.pid), 600), (
            "the first run never ran YADE"
        )
        yield first, command, work
    finally:
        os.killpg(first.pid, signal.SIGKILL)
        first.wait()


def test_a_second_run_on_a_tree_in_use_stops_at_once_naming_the_lock(first_run):
    first, command, work = first_run
    started = time.monotonic()
    second = subprocess.run(command, capture_output=True, text=True, timeout=300)
    took = time.monotonic() - started
    assert second.returncode != 0
    assert f"run.sh: another run works in {work} (Snakemake, pid " in second.stderr, second.stderr[-2000:]
    assert f"{work}/.snakemake/locks/" in second.stderr and "wait for it to end, or stop it" in second.stderr
    assert "Building DAG" not in second.stdout + second.stderr  # no Snakemake of its own started
    assert took < 120, took
    assert first.poll() is None  # the first run goes on


def test_a_report_built_while_a_run_goes_on_is_refused_naming_the_lock(first_run):
    first, command, work = first_run
    report = [sys.executable, str(REPO / "tools" / "build_report.py"), *command[1:]]
    started = time.monotonic()
    proc = subprocess.run(report, capture_output=True, text=True, timeout=300)
    took = time.monotonic() - started
    assert proc.returncode != 0
    assert f"tools/build_report.py: a run works in {work} and holds its lock, {work}/.snakemake/locks/" in proc.stderr
    assert "Wait for it to end and build the report again" in proc.stderr, proc.stderr[-2000:]
    assert "Building DAG" not in proc.stdout + proc.stderr  # no Snakemake started
    assert not list((work / "results" / "two_runs").glob("*report.html*"))
    assert took < 60, took
    assert first.poll() is None  # the first run goes on
