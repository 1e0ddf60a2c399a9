"""Runs that fail: a crashed YADE is retried and the retry is the run (without retries the job
fails and records nothing); a corrupt run file stops the pipeline naming it; a diverging run is
recorded as failed with its cause, excluded from the statistics and listed in the report."""

import hashlib
import json
import subprocess

import numpy as np
import pytest
import xarray as xr

from fault_util import same_run
from granular.io.runfile import read_run
from workflow_util import (
    smoke_config,
    snakemake,
    write_config,
)

pytestmark = pytest.mark.slow  # real YADE scenes and Snakemake runs (tests/README.md)


CRASH_ONCE = """#!/bin/sh
# a YADE that crashes (SIGKILL, as the OOM killer would) the first time it is started, then is YADE
marker="$(dirname "$0")/crashed-once"
if [ ! -e "$marker" ]; then : > "$marker"; kill -KILL $$; fi
exec yade "$@"
"""


def crash_once_config(tmp_path, retries):
    wrapper = tmp_path / "bin" / "yade-crash-once"
    wrapper.parent.mkdir(parents=True, exist_ok=True)
    wrapper.write_text(CRASH_ONCE)
    wrapper.chmod(0o755)
    config = smoke_config()
    config["scenes"] = {"case1": config["scenes"]["case1"]}
    config["scenes"]["case1"]["seeds"]["count"] = 1
    config["yade"].update(executable=str(wrapper), retries=retries)
    return write_config(tmp_path / f"crash{retries}.yaml", config), wrapper


def test_a_crashed_yade_is_retried_and_the_retry_is_the_run(tmp_path):
    """A transient crash (YADE killed by a signal) is not a recorded failure: the job fails, Snakemake's
    retry (yade.retries: 1) runs it again, and the run file equals a run that never crashed."""
    configfile, wrapper = crash_once_config(tmp_path, retries=1)
    target = "results/smoke/case1/runs/1.npz"
    result = snakemake(tmp_path / "work", target, configfile=configfile)
    assert (wrapper.parent / "crashed-once").exists()  # it did crash once
    assert "YADE exited with code -9 for seed 1" in result.stdout + result.stderr
    plain = smoke_config()
    plain["scenes"] = {"case1": plain["scenes"]["case1"]}
    plain["scenes"]["case1"]["seeds"]["count"] = 1
    snakemake(tmp_path / "plain", target, configfile=write_config(tmp_path / "plain.yaml", plain))
    assert read_run(tmp_path / "work" / target).meta["status"] == "ok"
    assert same_run(tmp_path / "work" / target, tmp_path / "plain" / target)


def test_a_crashed_yade_without_retries_fails_the_job_and_records_nothing(tmp_path):
    configfile, _ = crash_once_config(tmp_path, retries=0)
    target = "results/smoke/case1/runs/1.npz"
    result = snakemake(tmp_path / "work", target, configfile=configfile, check=False)
    assert result.returncode != 0
    assert "YADE exited with code -9 for seed 1" in result.stdout + result.stderr
    assert not (tmp_path / "work" / target).exists()  # not recorded as a failed run


def test_corrupt_run_file_stops_with_its_name(smoke_run, tmp_path):
    workdir, configfile = smoke_run
    subprocess.run(["cp", "-a", str(workdir), str(tmp_path / "copy")], check=True)
    copy = tmp_path / "copy"
    victim = copy / "results" / "smoke" / "case1" / "runs" / "2.npz"
    data = victim.read_bytes()
    victim.write_bytes(data[: len(data) // 3])  # truncated, and newer than its extract
    result = snakemake(copy, "results/smoke/case1/ensemble.nc", configfile=configfile, check=False)
    assert result.returncode != 0
    assert "results/smoke/case1/runs/2.npz" in result.stdout + result.stderr
    assert "not a readable run file" in result.stdout + result.stderr
    # and the extract's log has the traceback (every script sets up its log with granular.io.snakemake_job.start)
    log = (copy / "results" / "smoke" / "case1" / "logs" / "extract" / "2.log").read_text()
    assert "Traceback" in log and "RunFileError" in log and "not a readable run file" in log
    # nothing already computed is lost
    assert (copy / "results" / "smoke" / "case1" / "runs" / "1.npz").exists()
    assert (copy / "results" / "smoke" / "case1" / "extract" / "1.json").exists()


def test_diverging_run_is_recorded_as_failed_excluded_and_listed_in_the_report(tmp_path):
    config = smoke_config()
    unstable = json.loads(json.dumps(config["scenes"]["case1"]))
    unstable["seeds"]["count"] = 1
    unstable["simulation"]["testing"] = {"dt_factor": 50.0}
    config["scenes"] = {"case1": config["scenes"]["case1"], "unstable": unstable}
    config["scenes"]["case1"]["seeds"]["count"] = 2
    configfile = write_config(tmp_path / "unstable.yaml", config)
    snakemake(tmp_path, configfile=configfile)  # the whole study, analysis included
    ds = xr.open_dataset(tmp_path / "results" / "smoke" / "unstable" / "ensemble.nc")
    assert list(ds["status"].values) == ["failed"]
    assert "guard tripped" in str(ds["cause"].values[0])
    assert np.isnan(ds["extensive_stress"]).all()
    failed = (tmp_path / "results" / "smoke" / "unstable" / "failed_runs.tsv").read_text()
    assert "guard tripped" in failed and failed.splitlines()[1].startswith("1\t")
    # excluded from the statistics: the scene's analysis counts no successful run
    summary = json.loads((tmp_path / "results" / "smoke" / "summary.json").read_text())
    assert summary["scenes"]["unstable"]["n_ok"] == 0
    assert summary["scenes"]["case1"]["n_ok"] == 2
    # listed in the report's table of failed runs, with the cause
    listed = (tmp_path / "results" / "smoke" / "tables" / "failed_runs.csv").read_text().splitlines()
    assert len(listed) == 2 and listed[1].startswith("unstable,1,") and "guard tripped" in listed[1]
    # its VTK files (the first seed's, vtk.seeds' default) exist and are empty: nothing to show
    vtk = tmp_path / "results" / "smoke" / "unstable" / "vtk"
    assert "1_final.vtm" in (vtk / "1.pvd").read_text()
    for part in ("grains", "contacts", "boundaries"):
        text = (vtk / "1_final" / f"{part}.vtp").read_text(errors="replace")
        assert 'NumberOfPoints="0"' in text, part
    snakemake(tmp_path, "--report", str(tmp_path / "report.html"), configfile=configfile)
    assert "failed_runs.csv" in (tmp_path / "report.html").read_text()
    # a failed run names its scene config like a finished one, so the gather can refuse mixed configs
    for scene, seed in (("unstable", 1), ("case1", 1)):
        scene_json = json.loads((tmp_path / "results" / "smoke" / scene / "scene.json").read_text())
        meta = read_run(tmp_path / "results" / "smoke" / scene / "runs" / f"{seed}.npz").meta
        canonical = json.dumps(scene_json, sort_keys=True, separators=(",", ":"))  # yade/FORMAT.md
        assert meta["config_hash"] == hashlib.sha256(canonical.encode()).hexdigest(), scene
    # recorded, so a rerun does not retry it
    again = snakemake(tmp_path, "-n", configfile=configfile)
    assert "Nothing to be done" in again.stdout + again.stderr
