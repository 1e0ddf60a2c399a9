"""tools/migrate_layout.py moves results of the layout before studies (everything straight under
results/) into results/<study>/ with their times, prints the same command as the workflow's stop
(tests/test_studies.py) with -n, and moves nothing when a place in the study folder is taken."""

import subprocess
import sys

import pytest

from workflow_util import REPO, file_states

pytestmark = pytest.mark.quick  # starts neither YADE nor Snakemake (tests/README.md)

TOOL = str(REPO / "tools" / "migrate_layout.py")
OLD_LAYOUT = ("case1/runs/1.npz", "case1/ensemble.nc", "case1/scene.json", "summary.json", "tables/scenes.csv")


def old_layout(workdir):
    for name in OLD_LAYOUT:
        path = workdir / "results" / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(name)
    return file_states(workdir / "results")


def tool(workdir, *args):
    return subprocess.run([sys.executable, TOOL, *args], cwd=workdir, capture_output=True, text=True)


def test_the_tool_moves_the_old_layout_into_the_study_folder_with_its_times(tmp_path):
    before = old_layout(tmp_path)
    dry = tool(tmp_path, "-n", "--config", "study=smoke")
    assert dry.returncode == 0, dry.stderr
    expected = "mkdir -p results/smoke && mv results/case1 results/summary.json results/tables results/smoke/"
    assert dry.stdout.strip() == expected
    assert file_states(tmp_path / "results") == before  # -n moves nothing
    moved = tool(tmp_path, "--configfile", str(REPO / "config" / "smoke.yaml"))
    assert moved.returncode == 0, moved.stderr
    after = {name.removeprefix("smoke/"): state for name, state in file_states(tmp_path / "results").items()}
    assert after == before  # every file moved, bytes and times kept
    assert tool(tmp_path, "--config", "study=smoke").returncode == 0  # nothing left to move


def test_the_tool_moves_nothing_when_the_study_folder_has_an_entry_already(tmp_path):
    before = old_layout(tmp_path)
    (tmp_path / "results" / "smoke" / "tables").mkdir(parents=True)
    result = tool(tmp_path, "--config", "study=smoke")
    assert result.returncode != 0
    assert "results/smoke/ already has tables; nothing was moved" in result.stderr
    assert file_states(tmp_path / "results") == before  # the empty results/smoke/tables has no file
