"""Shared test setup: the repo's paths, the analysis package on sys.path, the tools the tests run."""
import os
import shutil
import sys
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
