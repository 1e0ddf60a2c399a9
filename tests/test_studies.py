"""One results folder per study: a config writes only under results/<study>/. Study A,
then study B (the same scene name, another scene config), then A again: every file of A stays as it
was (bytes and mtimes) and the second A has nothing to do; run.sh puts each report in its study's
folder. The gather refuses run files of mixed scene configs and names them, deleting nothing. A
results/ laid out the old way stops the workflow with the command that moves it."""

import re
import shutil
import subprocess

from granular.io.runfile import read_run
from workflow_util import REPO, file_states, job_counts, smoke_config, snakemake, write_config

WORKSTATION = str(REPO / "profiles" / "workstation")


def test_study_b_leaves_every_file_of_study_a_alone(studies):
    workdir, _, _, a_files, b_output = studies
    results = workdir / "results"
    assert sorted(p.name for p in results.iterdir()) == ["study_a", "study_b"]
    assert file_states(results / "study_a") == a_files
    for name in (
        "case1/runs/1.npz",
        "case1/scene.json",
        "case1/ensemble.nc",
        "summary.json",
        "tables/scenes.csv",
        "figures/b_vs_P.png",
        "logs/summary.log",
        "report.html",
        "case1/benchmarks/simulate/1.tsv",
    ):
        assert name in a_files, name
        assert (results / "study_b" / name).exists(), name
    assert f"report at {workdir}/results/study_b/report.html" in b_output
    # the same scene name, two scene configs: each study's runs are its own config's
    hashes = {
        study: read_run(results / study / "case1" / "runs" / "1.npz").meta["config_hash"]
        for study in ("study_a", "study_b")
    }
    assert hashes["study_a"] != hashes["study_b"]


def test_study_a_again_recomputes_nothing(studies):
    workdir, study_a, _, a_files, _ = studies
    dry = snakemake(workdir, "--profile", WORKSTATION, "-n", configfile=study_a)
    assert job_counts(dry.stdout) == {}, dry.stdout[-2000:]
    assert "Nothing to be done" in dry.stdout + dry.stderr
    snakemake(workdir, "--profile", WORKSTATION, configfile=study_a)  # for real, not only planned
    assert file_states(workdir / "results" / "study_a") == a_files


def test_gather_refuses_runs_of_another_scene_config_and_names_them(studies, tmp_path):
    workdir, _, _, _, _ = studies
    copy = tmp_path / "copy"
    subprocess.run(["cp", "-a", str(workdir), str(copy)], check=True)
    # a run file of study B's case1 (another scene config) lands among study A's, as when results
    # are merged from two machines: Snakemake sees a newer run file, re-extracts it and gathers
    runs = copy / "results" / "study_a" / "case1" / "runs"
    shutil.copyfile(copy / "results" / "study_b" / "case1" / "runs" / "2.npz", runs / "2.npz")
    result = snakemake(copy, "results/study_a/case1/ensemble.nc", configfile=copy / "a.yaml", check=False)
    message = result.stdout + result.stderr
    assert result.returncode != 0
    assert "come from 2 different scene configs" in message, message[-4000:]
    assert "come from 2 different scene configs" in (copy / "results/study_a/case1/logs/gather.log").read_text()
    # both groups named, each with its file
    assert re.search(r"config_hash \w+: 1 run\(s\): results/study_a/case1/extract/1.json", message), message[-4000:]
    assert re.search(r"config_hash \w+: 1 run\(s\): results/study_a/case1/extract/2.json", message), message[-4000:]
    # nothing already computed is deleted
    for name in ("runs/1.npz", "runs/2.npz", "extract/1.json", "extract/2.json"):
        assert (copy / "results" / "study_a" / "case1" / name).exists(), name


OLD_LAYOUT = (
    "case1/runs/1.npz",
    "case1/ensemble.nc",
    "case1/scene.json",
    "summary.json",
    "tables/scenes.csv",
    "report.html",
)


def test_old_layout_stops_with_the_command_that_moves_it(tmp_path):
    for name in OLD_LAYOUT:
        path = tmp_path / "results" / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(name)
    before = file_states(tmp_path / "results")
    configfile = write_config(tmp_path / "smoke.yaml", smoke_config())
    for args in (("-n",), ()):
        result = snakemake(tmp_path, *args, configfile=configfile, check=False)
        message = result.stdout + result.stderr
        assert result.returncode != 0
        assert "results/ is laid out the old way" in message, message[-3000:]
        assert (
            "mkdir -p results/smoke && mv results/case1 results/report.html results/summary.json "
            "results/tables results/smoke/"
        ) in message, message[-3000:]
    assert file_states(tmp_path / "results") == before  # nothing moved, deleted or added


def test_the_printed_command_migrates_finished_runs_without_recomputing(studies, tmp_path):
    workdir, _, _, _, _ = studies
    old = tmp_path / "old"
    subprocess.run(["cp", "-a", str(workdir), str(old)], check=True)
    # study A's results as the layout before studies had them, without any Snakemake record of them
    shutil.rmtree(old / "results" / "study_b")
    for entry in (old / "results" / "study_a").iterdir():
        entry.rename(old / "results" / entry.name)
    (old / "results" / "study_a").rmdir()
    shutil.rmtree(old / ".snakemake" / "metadata")
    result = snakemake(old, "-n", configfile=old / "a.yaml", check=False)
    command = re.search(r"^\s+(mkdir -p results/study_a && mv .*)$", result.stdout + result.stderr, re.M)
    assert result.returncode != 0 and command, (result.stdout + result.stderr)[-3000:]
    before = {name: state[:2] for name, state in file_states(old / "results").items()}
    subprocess.run(["bash", "-c", command.group(1)], cwd=old, check=True)
    after = {name.removeprefix("study_a/"): state[:2] for name, state in file_states(old / "results").items()}
    assert after == before  # moved, with their times
    again = snakemake(old, "--profile", WORKSTATION, "-n", configfile=old / "a.yaml")
    assert job_counts(again.stdout) == {}, again.stdout[-2000:]


def test_run_sh_finds_the_study_of_its_arguments(tmp_path):
    other = write_config(tmp_path / "other.yaml", dict(smoke_config(), study="other"))
    cases = {
        (): "results/default",
        ("--configfile", "config/smoke.yaml"): "results/smoke",
        ("--cores", "2", "--configfile", "config/smoke.yaml", str(other), "-n"): "results/other",
        ("--configfile=config/knobs.yaml",): "results/knobs",
        ("--configfile", "config/smoke.yaml", "--config", "study=renamed"): "results/renamed",
    }
    for args, expected in cases.items():
        printed = subprocess.run(
            [str(REPO / ".venv" / "bin" / "python"), "tools/results_dir.py", *args],
            cwd=REPO,
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
        assert printed == expected, args
