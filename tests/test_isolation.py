"""What the pipeline must not do to the machine: config strings reach commands without a shell, and
nothing it starts listens on a host port (YADE's own servers stay in an isolated network)."""

import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from fault_util import descendants, listening_ports_of, pause_write_env, yade_scene_under
from workflow_util import (
    REPO,
    SNAKEMAKE,
    smoke_config,
    wait_until,
    write_config,
)

pytestmark = pytest.mark.slow  # real YADE scenes and Snakemake runs (tests/README.md)


# Shell payloads in the one free-form config string that reaches a command line, yade.executable
# (scene and study names are restricted to [A-Za-z0-9_-] by the schema): directory names that are
# harmless as a path but create a marker file in the job's working directory if a shell ever parses
# the command. Two forms: command separators and command substitution.
MARKERS = ("PWNED_SEMICOLON", "PWNED_SUBSTITUTION")


PAYLOAD_DIRS = ("x;touch PWNED_SEMICOLON;y", "$(touch PWNED_SUBSTITUTION)")


def run_with_shell_payloads(tmp_path, snakefile):
    """One smoke case1 seed with yade.executable = <tmp>/x;touch …;y/$(touch …)/yade (a symlink to
    the real yade), through the given Snakefile. Returns (snakemake result, markers found anywhere
    under tmp_path or in the current directory)."""
    odd = tmp_path.joinpath(*PAYLOAD_DIRS)
    odd.mkdir(parents=True)
    (odd / "yade").symlink_to(shutil.which("yade"))
    config = smoke_config()
    config["yade"]["executable"] = str(odd / "yade")
    config["scenes"] = {"case1": config["scenes"]["case1"]}
    config["scenes"]["case1"]["seeds"]["count"] = 1
    configfile = write_config(tmp_path / "odd.yaml", config)
    result = subprocess.run(
        [
            SNAKEMAKE,
            "-s",
            str(snakefile),
            "--directory",
            str(tmp_path / "work"),
            "--cores",
            "1",
            "results/smoke/case1/runs/1.npz",
            "--configfile",
            str(configfile),
        ],
        capture_output=True,
        text=True,
        timeout=600,
    )
    found = sorted({p.name for m in MARKERS for p in [*tmp_path.rglob(m), Path.cwd() / m] if p.exists()})
    return result, found


def test_config_strings_reach_commands_without_a_shell(tmp_path):
    # no rule runs a shell command: every rule is a script, and YADE is started from an argument list
    for rules in (REPO / "workflow" / "rules").glob("*.smk"):
        assert not re.search(r"^\s+shell:", rules.read_text(), re.M), rules
    result, found = run_with_shell_payloads(tmp_path, REPO / "Snakefile")
    assert found == [], f"a shell ran a config value: {found}"
    assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-4000:]
    assert (tmp_path / "work" / "results" / "smoke" / "case1" / "runs" / "1.npz").exists()


def test_the_shell_payload_check_fails_when_a_command_goes_through_a_shell(tmp_path):
    """The check above has power: in a scratch copy of the workflow whose run_scene.py joins the YADE
    command into one string for `shell=True`, the same run leaves both markers behind."""
    copy = tmp_path / "repo"
    shutil.copytree(
        REPO,
        copy,
        symlinks=True,
        ignore=shutil.ignore_patterns(".git", ".venv", "results", ".snakemake", "__pycache__"),
    )
    script = copy / "workflow" / "scripts" / "run_scene.py"
    text = script.read_text()
    routed = text.replace(
        "proc = subprocess.Popen(command, ", "proc = subprocess.Popen(' '.join(command), shell=True, "
    )
    assert routed != text, "run_scene.py changed: update the shell-routing edit of this test"
    script.write_text(routed)
    _, found = run_with_shell_payloads(tmp_path / "run", copy / "Snakefile")
    assert found == sorted(MARKERS), found


def test_the_yade_watch_sees_only_its_own_process_tree():
    """A process whose command line names yade/scene.py outside the watched tree is not seen (a
    machine-wide pgrep would see it); one inside it is."""
    sleeper = [sys.executable, "-c", "import time; time.sleep(20)", "/x/yade/scene.py"]
    decoy = subprocess.Popen(sleeper)
    root = subprocess.Popen(["sh", "-c", "sleep 20"])
    inside = subprocess.Popen(
        ["sh", "-c", " ".join(sleeper[:1] + ["-c", "'import time; time.sleep(20)'"] + sleeper[3:]) + " & wait"],
        start_new_session=True,
    )
    try:
        # wait for both children to be there (on a loaded machine a start takes what it takes)
        assert wait_until(lambda: yade_scene_under(inside.pid) and yade_scene_under(decoy.pid), 120)
        assert subprocess.run(["pgrep", "-f", "yade/scene.py"], capture_output=True).returncode == 0
        assert not yade_scene_under(root.pid)
        assert yade_scene_under(inside.pid)
    finally:
        os.killpg(inside.pid, signal.SIGKILL)  # its own session: the shell and its python child
        for proc in (decoy, root, inside):
            proc.kill()
            proc.wait()


def ports_opened_by_a_run(tmp_path, isolate_network):
    """Host ports on which the run's processes listen: watched all through the run, and for certain
    while a YADE of the run is alive with its servers up: its first run-file write pauses (the hook of
    tests/pause_write) until the ports have been read, then goes on."""
    config = smoke_config()
    config["yade"]["isolate_network"] = isolate_network
    config["scenes"] = {"case1": config["scenes"]["case1"]}
    config["scenes"]["case1"]["seeds"]["count"] = 2
    configfile = write_config(tmp_path / "ports.yaml", config)
    runs = tmp_path / "results" / "smoke" / "case1" / "runs"
    runs.mkdir(parents=True)
    claim, release = tmp_path / "paused", tmp_path / "release"
    job = subprocess.Popen(
        [
            str(REPO / ".venv" / "bin" / "snakemake"),
            "-s",
            str(REPO / "Snakefile"),
            "results/smoke/case1/ensemble.nc",
            "--directory",
            str(tmp_path),
            "--cores",
            "2",
            "--configfile",
            str(configfile),
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env=pause_write_env(runs, claim, release),
    )
    seen = set()
    yade_seen = False
    try:
        while job.poll() is None:
            seen |= listening_ports_of(job.pid)
            yade_seen = yade_seen or yade_scene_under(job.pid)
            if claim.exists() and not release.exists():  # a YADE of the run, paused in its write
                writer = int(claim.read_text().split()[1])
                assert writer in descendants(job.pid) and yade_scene_under(job.pid)
                # YADE starts its servers before the scene runs: they are up, or isolated, by now
                seen |= listening_ports_of(job.pid)
                yade_seen = True
                release.touch()
            time.sleep(0.1)
    finally:
        release.touch()
    assert job.returncode == 0
    assert yade_seen and claim.exists(), "no YADE of the run was seen while it ran"
    return seen


def test_nothing_the_pipeline_starts_listens_on_a_host_port(tmp_path):
    seen = ports_opened_by_a_run(tmp_path, isolate_network=True)
    assert not seen, f"new listening ports on the host while the pipeline ran: {sorted(seen)}"


def test_the_port_watch_sees_yade_servers_when_not_isolated(tmp_path):
    # the check above can fail: bare YADE opens its telnet (9000+) and XMLRPC (21000+) servers
    seen = ports_opened_by_a_run(tmp_path, isolate_network=False)
    assert any(9000 <= port < 9100 or 21000 <= port < 21100 for port in seen), seen
