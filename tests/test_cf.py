"""The smoke run's datasets against the CF version they declare (workflow/DATASET.md, "Conventions"):
the IOOS compliance-checker (pinned in requirements.lock) at that version on every netCDF file the run
makes, and by hand, read with netCDF4 itself (raw attributes, no decoding), the rules the project
adds that the checker does not ask for (a long_name and UDUNITS units on every numeric variable, the
ragged array's offsets, the study's reference)."""

import json
import re
import subprocess
import sys
from pathlib import Path

import netCDF4
import numpy as np
import pytest

CONVENTIONS = "CF-1.8"
CHECKER = Path(sys.executable).parent / "compliance-checker"
# UDUNITS spellings of the units the datasets use (CF 3.1: units must be UDUNITS-parseable)
UDUNITS = {"m", "m2", "Pa", "J/m", "N/m", "N/m3", "s", "1", "J", "degree", "rad"}  # plane angles: degree, rad
# Checks that raise inside compliance-checker 6.1 instead of reporting: strict monotonicity subtracts
# neighbouring values, which fails on the string-valued label coordinates `point`, `component` and
# `state` (workflow/DATASET.md, "Conventions"). Any other exception fails the test.
KNOWN_CHECKER_EXCEPTIONS = {"check_coordinate_variables_strict_monotonicity"}


def datasets(smoke_run):
    workdir, _ = smoke_run
    base = workdir / "results" / "smoke"
    return sorted(base.glob("*/ensemble.nc")) + sorted(base.glob("*/grains.nc")) + sorted(base.glob("*/bands.nc"))


def test_every_dataset_declares_cf_1_8_and_references_the_study(smoke_run):
    paths = datasets(smoke_run)
    assert len(paths) == 9  # case1, case2, packing × ensemble, grains, bands
    for path in paths:
        with netCDF4.Dataset(path) as nc:
            assert nc.getncattr("Conventions") == CONVENTIONS, path  # CF 2.6.1
            reference = nc.getncattr("references")
            assert "Tejada" in reference and "Boussinesq-like problems in discrete media" in reference, path


def checker_report(path, out):
    """compliance-checker at the file's declared CF version, as an archive would run it: (failed
    checks by priority {"high": [messages], …}, {check that raised: message})."""
    version = netCDF4.Dataset(path).getncattr("Conventions").removeprefix("CF-")
    result = subprocess.run(
        [str(CHECKER), "--test", f"cf:{version}", "--format", "json", "--output", str(out), str(path)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert out.exists(), (path, result.returncode, result.stderr)
    report = json.loads(out.read_text())[f"cf:{version}"]
    failed = {
        priority: [
            msg
            for check in report[f"{priority}_priorities"]
            if check["value"][0] < check["value"][1]
            for msg in check["msgs"] or [check["name"]]
        ]
        for priority in ("high", "medium", "low")
    }
    raised = dict(re.findall(rf"^cf:{re.escape(version)}\.(\w+): (.*)$", result.stderr, flags=re.MULTILINE))
    return failed, raised


def test_the_compliance_checker_passes_every_netcdf_file_of_the_smoke_run(smoke_run, tmp_path):
    """No error (the checker's high priority) and no warning (medium, low) on any netCDF file the
    run writes, whatever its name, at the CF version the file declares."""
    workdir, _ = smoke_run
    paths = sorted((workdir / "results" / "smoke").rglob("*.nc"))
    assert {p.name for p in paths} >= {"ensemble.nc", "grains.nc"} and len(paths) >= 6, paths
    for k, path in enumerate(paths):
        failed, raised = checker_report(path, tmp_path / f"{k}.json")
        assert failed == {"high": [], "medium": [], "low": []}, (path, failed)
        assert set(raised) <= KNOWN_CHECKER_EXCEPTIONS, (path, raised)


def test_every_variable_has_a_long_name_and_udunits_units_and_labels_have_none(smoke_run):
    for path in datasets(smoke_run):
        with netCDF4.Dataset(path) as nc:
            for name, var in nc.variables.items():
                attrs = var.ncattrs()
                assert "long_name" in attrs and var.long_name.strip(), (path, name)
                if var.dtype is str:
                    assert "units" not in attrs, (path, name, "a label has no units")
                else:  # CF asks units only of dimensional quantities; the project of every number
                    assert var.units in UDUNITS, (path, name, var.units)


def test_grains_are_a_contiguous_ragged_array(smoke_run):
    """CF 9.3.3: the count variable (an integer variable with `sample_dimension`) gives the number of
    elements of each instance, stored contiguously along the sample dimension."""
    workdir, _ = smoke_run
    for path in sorted((workdir / "results" / "smoke").glob("*/grains.nc")):
        with netCDF4.Dataset(path) as nc:
            counts = [v for v in nc.variables.values() if "sample_dimension" in v.ncattrs()]
            assert len(counts) == 1, path
            count = counts[0]
            assert np.issubdtype(count.dtype, np.integer) and count.dimensions == ("run",)
            dim = count.sample_dimension
            assert dim in nc.dimensions
            assert int(np.sum(count[:])) == nc.dimensions[dim].size
            first = np.concatenate([[0], np.cumsum(count[:])[:-1]])
            assert np.array_equal(nc["first_grain"][:], first)
            for name, var in nc.variables.items():
                if dim in var.dimensions:
                    assert var.dimensions[0] == dim, (path, name)  # per-grain data runs along it


@pytest.mark.parametrize("name", ["ensemble.nc", "grains.nc"])
def test_xarray_reads_the_cf_attributes(smoke_run, name):
    import xarray as xr

    workdir, _ = smoke_run
    ds = xr.open_dataset(workdir / "results" / "smoke" / "case2" / name)
    assert ds.attrs["Conventions"] == CONVENTIONS
    assert ds["stress" if name == "grains.nc" else "extensive_stress"].attrs["units"] == "J/m"
