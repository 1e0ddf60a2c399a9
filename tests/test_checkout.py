"""The package's door to its checkout (src/granular/checkout.py) and what it makes of the package:
editable-only. No other module of the package finds a file from its own location; a wheel of the
package is refused when it is built (tools/editable_only.py) and a copy of the package away from its
checkout when it is imported; an editable install into a fresh virtualenv outside the checkout
reads the checkout's yade/, schemas and shared scenes.

The fresh virtualenvs get setuptools (the build backend's base) copied from this virtualenv, as pip
installed it, and pip runs from this virtualenv (`pip --python`), so no package index is needed."""

import importlib.metadata
import re
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

from granular import checkout

REPO = Path(__file__).resolve().parents[1]
PACKAGE = REPO / "src" / "granular"
DOOR = PACKAGE / "checkout.py"
OWN_LOCATION = re.compile(r"\b__file__\b")


def finds_files_from_its_location(path):
    return bool(OWN_LOCATION.search(path.read_text()))


@pytest.mark.quick
def test_only_the_door_finds_files_from_its_own_location():
    finding = [p.relative_to(REPO) for p in sorted(PACKAGE.rglob("*.py")) if finds_files_from_its_location(p)]
    assert finding == [DOOR.relative_to(REPO)], f"modules that find a file from where they are: {finding}"


@pytest.mark.quick
def test_the_door_names_what_the_package_reads_and_all_of_it_is_there():
    assert checkout.ROOT == REPO
    assert checkout.missing() == []
    assert checkout.missing([checkout.ROOT / "no such folder"]) == [checkout.ROOT / "no such folder"]
    assert checkout.yade_module("disks").__file__ == str(checkout.YADE_DIR / "disks.py")


def fresh_venv(where):
    """A virtualenv of this Python with setuptools only (copied file by file from this one's)."""
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(where)], check=True, timeout=120)
    python = where / "bin" / "python"
    site = Path(
        subprocess.run(
            [python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
    )
    here = Path(sysconfig.get_paths()["purelib"])
    for file in importlib.metadata.distribution("setuptools").files:
        source = (here / file).resolve()
        if source.is_relative_to(here) and source.is_file():
            (site / file).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, site / file)
    return python, site


def pip_install(python, *args):
    return subprocess.run(
        [sys.executable, "-m", "pip", "--python", str(python), "install", "--no-deps", "--no-index"]
        + ["--no-build-isolation", *args],
        capture_output=True,
        text=True,
        timeout=600,
    )


def imports_granular(python, cwd):
    return subprocess.run([python, "-c", "import granular"], cwd=cwd, capture_output=True, timeout=60).returncode == 0


@pytest.mark.slow  # pip runs in its helpers
def test_a_wheel_of_the_package_is_refused_with_the_reason(tmp_path):
    python, _ = fresh_venv(tmp_path / "venv")
    refused = pip_install(python, str(REPO))
    assert refused.returncode != 0, refused.stdout
    assert "granular is editable-only" in refused.stdout + refused.stderr, refused.stdout + refused.stderr
    assert "pip install -e <checkout>" in refused.stdout + refused.stderr
    assert not imports_granular(python, tmp_path)


@pytest.mark.slow
def test_an_editable_install_outside_the_checkout_reads_the_checkout(tmp_path):
    python, site = fresh_venv(tmp_path / "venv")
    assert not imports_granular(python, tmp_path)  # a fresh venv: nothing of this one's
    installed = pip_install(python, "-e", str(REPO))
    assert installed.returncode == 0, installed.stdout + installed.stderr
    # the package's dependencies (PyYAML, numpy) from this virtualenv, after the install
    (site / "dependencies.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    probe = f"""
from granular import checkout, config_files, scene
assert str(checkout.ROOT) == {str(REPO)!r}, checkout.ROOT
assert "push_speed" in scene.loading_defaults(), "the footing's defaults, from the simulation schema"
assert "case2" in config_files.load({str(REPO / "config" / "config.yaml")!r})["scenes"]
assert checkout.yade_module("disks").time_step
print("ok")
"""
    run = subprocess.run([python, "-c", probe], cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert run.returncode == 0 and run.stdout.strip() == "ok", run.stdout + run.stderr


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
    missing = (
        "has no yade, workflow/schemas/simulation.schema.yaml, workflow/schemas/analysis.schema.yaml, "
        "config/shared/study_scenes.yaml, config/shared/small_scenes.yaml"
    )
    assert missing in run.stderr, run.stderr
