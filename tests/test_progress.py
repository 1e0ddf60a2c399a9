"""The console progress of run.sh (src/granular/io/progress.py): live lines for a real YADE run while it runs
and none once it has ended, a watcher that does not outlive run.sh, and the end-of-run summary
against the smoke run's own files."""

import csv
import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from granular.io import progress
from scene_util import SCENE, YADE, have_yade

REPO = Path(__file__).resolve().parents[1]

pytestmark = pytest.mark.skipif(not have_yade(), reason="needs yade")
TINY = {"n_particles": 300, "box_width": 0.3, "deposition": {"friction_deg": 30.0}, "progress_interval_s": 0.2}


def test_a_running_deposition_shows_its_stage_and_progress_then_nothing(tmp_path):
    scene = tmp_path / "results" / "t" / "case1"
    (scene / "logs" / "simulate").mkdir(parents=True)
    cfg = scene / "scene.json"
    cfg.write_text(json.dumps(dict(TINY, name="case1")))
    log = scene / "logs" / "simulate" / "1.log"
    since = time.time()
    with open(log, "w") as out:
        proc = subprocess.Popen(YADE + [str(SCENE), str(cfg), "1", str(tmp_path / "1.npz")], stdout=out, stderr=out)
    seen = []
    try:
        while proc.poll() is None:
            lines = progress.report_lines(scene.parents[0], since)
            if lines and ": deposition, ~" in lines[0]:
                seen.append((lines, log.read_text()))
            time.sleep(0.3)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, log.read_text()[-3000:]
    assert seen, "no progress line while the deposition ran: " + log.read_text()[-2000:]
    lines, text = seen[-1]
    assert len(lines) == 1 and lines[0].split("] ", 1)[1].startswith("case1 seed 1: deposition, ~")
    # the KE ratio shown is one YADE printed (the last one at the time of the pass)
    printed = {f"{float(v):.1e}" for v in re.findall(r"ke_ratio=(\S+)", text)}
    shown = re.search(r"KE/\(W·D\) (\S+) →", lines[0]).group(1)
    assert shown in printed
    percent = int(re.search(r"~(\d+) %", lines[0]).group(1))
    assert 0 <= percent <= 100
    # once YADE has written its run file the packing is no longer listed
    assert progress.report_lines(scene.parents[0], since) == []
    # nor is a log from before the run started
    assert progress.report_lines(scene.parents[0], time.time() + 10) == []


def test_log_fraction_is_the_log_distance_from_peak_to_threshold():
    assert progress.log_fraction(1e-2, 1e-4, 1e-6) == pytest.approx(0.5)
    assert progress.log_fraction(1e-2, 1e-2, 1e-6) == 0.0
    assert progress.log_fraction(1e-2, 1e-8, 1e-6) == 1.0


def test_the_watcher_stops_when_run_sh_is_gone(tmp_path):
    """A killed run.sh runs no trap: the watcher must notice its parent is gone by itself."""
    script = (
        f'"{sys.executable}" -m granular.io.progress watch "{tmp_path}" --interval 1 --parent $$ & echo $!; sleep 60'
    )
    shell = subprocess.Popen(["bash", "-c", script], stdout=subprocess.PIPE, text=True)
    watcher = int(shell.stdout.readline())
    os.kill(shell.pid, signal.SIGKILL)
    shell.wait()
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:
        try:
            os.kill(watcher, 0)
        except ProcessLookupError:
            break
        time.sleep(0.2)
    else:
        os.kill(watcher, signal.SIGKILL)
        pytest.fail("the watcher outlived the shell that started it")


def test_summary_counts_packings_and_cpu_time_from_the_runs_own_files(smoke_run):
    from workflow_util import smoke_config

    workdir, _ = smoke_run
    results = workdir / "results" / "smoke"
    lines = progress.summary_lines(results)
    for scene, spec in smoke_config()["scenes"].items():
        line = next(x for x in lines if x.startswith(f"[summary] {scene}:"))
        failed = list(csv.DictReader(open(results / scene / "failed_runs.tsv"), delimiter="\t"))
        count = spec["seeds"]["count"]
        assert f"{count - len(failed)} packings done, {len(failed)} failed" in line, line
        cpu = 0.0
        for tsv in (results / scene / "benchmarks" / "simulate").glob("*.tsv"):
            header, *rows = [r.split("\t") for r in tsv.read_text().splitlines()]
            cpu += float(rows[-1][header.index("cpu_time")])
        assert f"{cpu / 60:.1f} CPU-min" in line, line
    assert any(x.startswith("[summary] deposition ") and " deposited, 0 failed" in x for x in lines), lines
    assert lines[-1].startswith("[summary] report: ")
