"""A full disk at the workflow's own writers (one of the faults a cluster run meets): the extract
written by the extract rule's script under Snakemake, and the report built by ./run.sh's last step
(tools/build_report.py), on a real file system that fills up (tmpfs, mounted by the test as root).
For each: the write fails with an error that names the file and says "disk full", nothing is left
under the output's name nor a temporary beside it, and once space is freed the same command
completes (the extract bit-identical to the first one)."""

import subprocess
import sys

import pytest

from test_disk_full import fill
from workflow_util import REPO, run_sh, snakemake, study_config, write_config

pytestmark = pytest.mark.slow  # a real ./run.sh and YADE (tests/README.md)

STUDY = "full_disk"


def mount(folder, size):
    folder.mkdir(exist_ok=True)
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(folder)], capture_output=True)
    if mounted.returncode != 0:
        # ./test.sh runs as root (README): a full disk that cannot be made is a failure, not a skip
        pytest.fail(f"cannot mount a tmpfs (./test.sh runs as root): {mounted.stderr.decode()[-200:]}")


def umount(folder):
    subprocess.run(["umount", "-l", str(folder)], check=False)


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    """(working directory on its own 1 GiB tmpfs, config file): a 300-grain study and its report."""
    work = tmp_path_factory.mktemp("full_disk") / "work"
    mount(work, "1g")
    try:
        configfile = write_config(work / "study.yaml", study_config(STUDY, 300, seeds=2))
        run_sh(work, configfile)
        yield work, configfile
    finally:
        umount(work)


def test_an_extract_on_a_full_disk(study):
    work, configfile = study
    extracts = work / "results" / STUDY / "case1" / "extract"
    target = f"results/{STUDY}/case1/extract/1.json"
    first = (extracts / "1.json").read_bytes()
    (extracts / "1.json").unlink()
    mount(extracts, "64k")  # the extract's folder alone on a small disk, filled
    try:
        filler = fill(extracts)
        proc = snakemake(work, target, configfile=configfile, check=False)
        assert proc.returncode != 0
        assert sorted(p.name for p in extracts.iterdir()) == ["filler"], "a partial extract or a temporary is left"
        assert f"disk full: {target} not written (No space left on device" in proc.stderr, proc.stderr[-3000:]
        filler.unlink()
        snakemake(work, target, configfile=configfile)
        assert sorted(p.name for p in extracts.iterdir()) == ["1.json"]
        assert (extracts / "1.json").read_bytes() == first
    finally:
        umount(extracts)
    (extracts / "1.json").write_bytes(first)


def test_the_report_on_a_full_disk(study):
    work, configfile = study
    results = work / "results" / STUDY
    report = results / "report.html"
    assert report.read_bytes().rstrip().endswith(b"</html>")
    report.unlink()
    filler = fill(work, leave=256 * 1024)  # room for Snakemake's own logs, not for the report (MBs)
    command = [sys.executable, str(REPO / "tools" / "build_report.py"), "--configfile", str(configfile)]
    command += ["--directory", str(work)]
    try:
        proc = subprocess.run(command, capture_output=True, text=True, timeout=900)
        assert proc.returncode != 0
        assert not report.exists() and not list(results.glob(".report.html*")), "a partial report is left"
        assert f"disk full: {report} not written (No space left on device" in proc.stderr, proc.stderr[-3000:]
    finally:
        filler.unlink()
    proc = subprocess.run(command, capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert report.read_bytes().rstrip().endswith(b"</html>") and not list(results.glob(".report.html*"))
