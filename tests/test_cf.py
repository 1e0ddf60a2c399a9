"""The smoke run's datasets against the CF-1.8 attribute rules they declare (workflow/DATASET.md,
"Conventions"), read with netCDF4 itself (raw attributes, no decoding)."""

import netCDF4
import numpy as np
import pytest

# UDUNITS spellings of the units the datasets use (CF 3.1: units must be UDUNITS-parseable)
UDUNITS = {"m", "m2", "Pa", "J/m", "N/m", "N/m3", "s", "1", "J", "degree", "rad"}  # degree, rad: plane angles


def datasets(smoke_run):
    workdir, _ = smoke_run
    base = workdir / "results" / "smoke"
    return sorted(base.glob("*/ensemble.nc")) + sorted(base.glob("*/grains.nc")) + sorted(base.glob("*/bands.nc"))


def test_every_dataset_declares_cf_and_describes_itself(smoke_run):
    paths = datasets(smoke_run)
    assert len(paths) == 9  # case1, case2, packing × ensemble, grains, bands
    for path in paths:
        with netCDF4.Dataset(path) as nc:
            assert nc.getncattr("Conventions") == "CF-1.8", path  # CF 2.6.1
            for name in ("title", "source", "references"):
                assert nc.getncattr(name).strip(), (path, name)  # CF 2.6.2


def test_every_variable_has_a_long_name_and_udunits_units_and_labels_have_none(smoke_run):
    for path in datasets(smoke_run):
        with netCDF4.Dataset(path) as nc:
            for name, var in nc.variables.items():
                attrs = var.ncattrs()
                assert "long_name" in attrs and var.long_name.strip(), (path, name)
                if var.dtype is str:
                    assert "units" not in attrs, (path, name, "a label has no units")
                else:
                    assert var.units in UDUNITS, (path, name, var.units)
                if "_FillValue" in attrs:  # CF 2.5.1: the fill value has the variable's type
                    assert np.asarray(var._FillValue).dtype == var.dtype, (path, name)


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
    assert ds.attrs["Conventions"] == "CF-1.8"
    assert ds["stress" if name == "grains.nc" else "extensive_stress"].attrs["units"] == "J/m"
