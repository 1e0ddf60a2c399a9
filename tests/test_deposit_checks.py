"""A deposit is checked like a run file (one of the faults a cluster run meets): a truncated or
unreadable one, or one from another deposit format or YADE version, is refused on load with its path
and the reason (both versions named); one from another machine is accepted, said so, and recorded in
the run file. Real YADE on a tiny scene; the foreign deposits are real deposits whose saved state
YADE saved again with one key changed (tests/yade_edit_deposit.py). The workflow's redo of a corrupt
deposit: tests/test_deposit_redo.py."""

import gzip
import json
import subprocess

import pytest

from fault_util import same_run
from granular.checkout import yade_module
from scene_util import REPO, SCENE, YADE, load
from test_deposit_format import CASE2

checks = yade_module("deposit_checks")
EDIT = REPO / "tests" / "yade_edit_deposit.py"


def yade(*args, check=True):
    proc = subprocess.run(YADE + [str(a) for a in args], capture_output=True, text=True, timeout=600)
    if check:
        assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    return proc


@pytest.fixture(scope="module")
def deposit(tmp_path_factory):
    """(folder, scene config, a real deposit of seed 1, the run file continued from it)."""
    folder = tmp_path_factory.mktemp("deposit")
    cfg = folder / "case2.json"
    cfg.write_text(json.dumps(dict(CASE2, name="case2")))
    made = folder / "1.yade.gz"
    yade(SCENE, "--deposit", cfg, 1, made)
    yade(SCENE, "--from-deposit", made, cfg, 1, folder / "plain.npz")
    return folder, cfg, made, folder / "plain.npz"


def edited(deposit, name, changes):
    folder, _, made, _ = deposit
    out = folder / f"{name}.yade.gz"
    yade(EDIT, made, out, changes)
    return out


def continue_from(deposit, source, name):
    folder, cfg, _, _ = deposit
    out = folder / f"{name}.npz"
    return yade(SCENE, "--from-deposit", source, cfg, 1, out, check=False), out


@pytest.mark.slow
def test_a_truncated_deposit_is_refused_with_its_path_and_the_reason(deposit):
    folder, _, made, _ = deposit
    truncated = folder / "truncated.yade.gz"
    truncated.write_bytes(made.read_bytes()[: made.stat().st_size // 2])
    proc, out = continue_from(deposit, truncated, "truncated")
    assert proc.returncode == 2 and not out.exists()
    assert f"bad deposit: deposit {truncated}: not a readable deposit: truncated" in proc.stderr, proc.stderr[-2000:]


@pytest.mark.slow
def test_a_deposit_whose_saved_state_is_not_json_is_refused(deposit):
    broken = edited(deposit, "broken", "not-json")
    proc, out = continue_from(deposit, broken, "broken")
    assert proc.returncode == 2 and not out.exists()
    assert f"deposit {broken}: not a readable deposit: its saved state" in proc.stderr and "not JSON" in proc.stderr


@pytest.mark.slow
def test_a_deposit_of_another_yade_version_is_refused_naming_both(deposit):
    here = load(deposit[3])[1]["yade_version"]
    foreign = edited(deposit, "old_yade", json.dumps({"yade_version": "2020.01a"}))
    proc, out = continue_from(deposit, foreign, "old_yade")
    assert proc.returncode == 2 and not out.exists()
    assert f"deposit {foreign}: written by YADE 2020.01a, this is YADE {here}" in proc.stderr, proc.stderr[-2000:]


@pytest.mark.slow
def test_a_deposit_of_another_format_is_refused_naming_both(deposit):
    foreign = edited(deposit, "old_format", json.dumps({"format": 0}))
    proc, out = continue_from(deposit, foreign, "old_format")
    assert proc.returncode == 2 and not out.exists()
    assert f"deposit {foreign}: written in deposit format 0, this yade/deposit.py reads format 1" in proc.stderr


@pytest.mark.slow
def test_a_deposit_from_another_machine_is_accepted_and_recorded(deposit):
    plain_meta = load(deposit[3])[1]
    elsewhere = dict(plain_meta["machine"], hostname="elsewhere", cpu="Another CPU")
    foreign = edited(deposit, "elsewhere", json.dumps({"machine": elsewhere}))
    proc, out = continue_from(deposit, foreign, "elsewhere")
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert f"deposit {foreign}: made on another machine (cpu 'Another CPU' here" in proc.stdout
    meta = load(out)[1]
    assert meta["deposit"]["machine"] == elsewhere and meta["machine"] == plain_meta["machine"]
    # the same packing continued: only the recorded deposit (its file name and machine) differs
    assert meta["deposit"]["file"] == "elsewhere.yade.gz"
    arrays, _ = load(out)
    plain, _ = load(deposit[3])
    assert set(arrays) == set(plain) and all((arrays[k] == plain[k]).all() for k in plain)
    assert not same_run(out, deposit[3])  # the meta tells them apart: its deposit entry


@pytest.mark.quick
def test_the_file_checks_name_the_cause(tmp_path):
    whole = tmp_path / "whole.yade.gz"
    with gzip.open(whole, "wb") as f:
        f.write(b"x" * 100_000 + bytes(range(256)) * 400)
    assert checks.unreadable(whole) is None
    data = whole.read_bytes()
    (tmp_path / "half.yade.gz").write_bytes(data[: len(data) // 2])
    assert checks.unreadable(tmp_path / "half.yade.gz").startswith("truncated")
    (tmp_path / "empty.yade.gz").write_bytes(b"")
    assert checks.unreadable(tmp_path / "empty.yade.gz") == "the file is empty"
    (tmp_path / "text.yade.gz").write_text("not gzip at all")
    assert checks.unreadable(tmp_path / "text.yade.gz").startswith("not a whole gzip file")
    assert checks.unreadable(tmp_path / "missing.yade.gz").startswith("cannot be read")
    (tmp_path / "status.json").write_text('{"status": "ok", "se')
    assert checks.status_problem(tmp_path / "status.json").startswith("not JSON")
    (tmp_path / "status.json").write_text('{"status": "ok", "seed": 1}')
    assert checks.status_problem(tmp_path / "status.json") is None
    state = {"format": 1, "yade_version": "2023.02a"}
    assert checks.writer_problem(state, 1, "2023.02a") is None
    assert checks.writer_problem(dict(state, yade_version=None), 1, "2023.02a") is None  # before it was recorded
    assert "YADE 2023.02a, this is YADE 2024.1" in checks.writer_problem(state, 1, "2024.1")
    assert "format 1, this yade/deposit.py reads format 2" in checks.writer_problem(state, 2, "2023.02a")
