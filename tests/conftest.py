"""Shared test setup: the repo's paths, the analysis package on sys.path, the tools the tests run."""

import os
import shutil
import sys
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "workflow" / "scripts"))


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
