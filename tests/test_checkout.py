"""The package's door to its checkout (src/granular/checkout.py): no other module of the package
finds a file from its own location, and a copy of the package away from its checkout is refused
when it is imported."""

import re
import shutil
import subprocess
import sys
from pathlib import Path

from granular import checkout

REPO = Path(__file__).resolve().parents[1]
PACKAGE = REPO / "src" / "granular"
DOOR = PACKAGE / "checkout.py"
OWN_LOCATION = re.compile(r"\b__file__\b")


def finds_files_from_its_location(path):
    return bool(OWN_LOCATION.search(path.read_text()))


def test_only_the_door_finds_files_from_its_own_location():
    finding = [p.relative_to(REPO) for p in sorted(PACKAGE.rglob("*.py")) if finds_files_from_its_location(p)]
    assert finding == [DOOR.relative_to(REPO)], f"modules that find a file from where they are: {finding}"


def test_the_door_names_what_the_package_reads_and_all_of_it_is_there():
    assert checkout.ROOT == REPO
    assert checkout.missing() == []
    assert checkout.missing([checkout.ROOT / "no such folder"]) == [checkout.ROOT / "no such folder"]
    assert checkout.yade_module("disks").__file__ == str(checkout.YADE_DIR / "disks.py")


def test_a_copy_of_the_package_away_from_its_checkout_is_refused_on_import(tmp_path):
    shutil.copytree(PACKAGE, tmp_path / "src" / "granular", ignore=shutil.ignore_patterns("__pycache__"))
    run = subprocess.run(  # the copy comes first on the path, before this venv's editable install
        [sys.executable, "-c", "import granular.scene"],
        cwd=tmp_path,
        env={"PYTHONPATH": str(tmp_path / "src")},
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert run.returncode != 0
    assert "NotInACheckout: the analysis package granular is editable-only" in run.stderr, run.stderr
    assert "has no yade, workflow/schemas/simulation.schema.yaml, config/shared/study_scenes.yaml" in run.stderr
