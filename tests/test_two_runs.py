"""Two runs on one results tree (issue 45): a second ./run.sh started while a first works in the same
directory stops at once, before any job, with a message that names the lock and says what to do; the
first run goes on untouched. A real second process."""

import os
import signal
import subprocess
import time

import pytest

from fault_util import yade_scene_under
from workflow_util import REPO, study_config, wait_until, write_config

pytestmark = pytest.mark.slow  # real ./run.sh and YADE (tests/conftest.py)


def test_a_second_run_on_a_tree_in_use_stops_at_once_naming_the_lock(tmp_path):
    configfile = write_config(tmp_path / "two.yaml", study_config("two_runs", 300, seeds=4))
    work = tmp_path / "work"
    command = [str(REPO / "run.sh"), "--configfile", str(configfile), "--directory", str(work)]
    with open(tmp_path / "first.log", "w") as log:
        first = subprocess.Popen(command, start_new_session=True, stdout=log, stderr=subprocess.STDOUT)
    try:
        assert wait_until(lambda: first.poll() is None and yade_scene_under(first.pid), 600), (
            "the first run never ran YADE"
        )
        started = time.monotonic()
        second = subprocess.run(command, capture_output=True, text=True, timeout=300)
        took = time.monotonic() - started
        assert second.returncode != 0
        assert f"run.sh: another run works in {work} (Snakemake, pid " in second.stderr, second.stderr[-2000:]
        assert f"{work}/.snakemake/locks/" in second.stderr and "wait for it to end, or stop it" in second.stderr
        assert "Building DAG" not in second.stdout + second.stderr  # no Snakemake of its own started
        assert took < 120, took
        assert first.poll() is None  # the first run goes on
    finally:
        os.killpg(first.pid, signal.SIGKILL)
        first.wait()
