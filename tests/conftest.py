"""Shared test setup: the repo's paths and the tools the tests run (the analysis package `granular` is
installed in the virtualenv by tools/install.sh)."""

import os
import shutil
import sys
import time
from pathlib import Path

import pytest

from tiers import DISAGREEMENTS, WORKFLOW_FIXTURES, disagreements

REPO = Path(__file__).resolve().parents[1]

# Tiers. `./test.sh -m quick` (a few minutes: unit, oracle and schema tests) runs the tests marked
# `quick` in their own files, those that start neither YADE nor Snakemake; tests/tiers.py checks each
# marker against what its test runs (tests/test_tiers.py fails on a disagreement; tests/README.md).
# `./test.sh` runs every tier, on two workers (pytest-xdist): the tests that share a workflow run (a
# session fixture) stay on one worker (xdist_group "workflow"), so that run is made once, and the
# SLURM tests with them (one cluster).


@pytest.hookimpl(tryfirst=True)  # before -m and -k deselect: the check sees every collected test
def pytest_collection_modifyitems(config, items):
    for item in items:
        if set(getattr(item, "fixturenames", ())) & WORKFLOW_FIXTURES or "slurm" in item.nodeid:
            item.add_marker(pytest.mark.xdist_group("workflow"))
    config.stash[DISAGREEMENTS] = disagreements(items)


@pytest.fixture(scope="session")
def repo():
    return REPO


@pytest.fixture(scope="session")
def snakemake_exe():
    exe = Path(sys.executable).parent / "snakemake"
    return str(exe) if exe.exists() else shutil.which("snakemake")


@pytest.fixture(scope="session")
def smoke_run(tmp_path_factory):
    """One real end-to-end run of config/smoke.yaml in a scratch directory, shared by the tests.
    SMOKE_WORKDIR=<dir> reuses (and brings up to date) an earlier one while developing tests."""
    from workflow_util import smoke_config, snakemake, write_config

    reuse = os.environ.get("SMOKE_WORKDIR")
    workdir = Path(reuse) if reuse else tmp_path_factory.mktemp("smoke")
    configfile = write_config(workdir / "smoke.yaml", smoke_config())
    snakemake(workdir, configfile=configfile)
    return workdir, configfile


@pytest.fixture(scope="session")
def studies(tmp_path_factory):
    """Two smoke-sized studies with the same scene name (case1) and different scene configs, run one
    after the other in one directory with ./run.sh: A, then B. Returns (workdir, config A, config B,
    A's files after A ran (file_states), run.sh's output for B)."""
    from workflow_util import file_states, run_sh, study_config, write_config

    workdir = tmp_path_factory.mktemp("studies")
    study_a = write_config(workdir / "a.yaml", study_config("study_a", n_particles=200))
    study_b = write_config(workdir / "b.yaml", study_config("study_b", n_particles=150))
    run_sh(workdir, study_a)
    a_files = file_states(workdir / "results" / "study_a")
    time.sleep(1.0)  # a rewrite of A's files by B would show in their mtimes
    b_output = run_sh(workdir, study_b).stdout
    return workdir, study_a, study_b, a_files, b_output
