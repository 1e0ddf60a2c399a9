"""The analysis package's build backend (pyproject.toml [build-system]): setuptools' own, for an
editable install only. The package reads yade/, workflow/schemas/ and config/shared/ from the
checkout it is installed from (src/granular/checkout.py), files that a wheel or a source archive
would not carry, so building either is refused with a message that says so, before anything is
built; `pip install -e <checkout>` (what tools/install.sh runs) builds as setuptools does.
tests/test_checkout.py installs the package both ways into a fresh virtualenv outside the checkout."""

from setuptools import build_meta

REFUSAL = (
    "granular is editable-only: it reads yade/, workflow/schemas/ and config/shared/ from the checkout "
    "it is installed from, which a wheel or a source archive would not carry. Install it with "
    "`pip install -e <checkout>` (tools/install.sh does)."
)


def _refuse(*args, **kwargs):
    raise SystemExit(REFUSAL)


get_requires_for_build_editable = build_meta.get_requires_for_build_editable
prepare_metadata_for_build_editable = build_meta.prepare_metadata_for_build_editable
build_editable = build_meta.build_editable

# pip asks for a wheel's build requirements first, so the refusal comes before any build
get_requires_for_build_wheel = prepare_metadata_for_build_wheel = build_wheel = _refuse
get_requires_for_build_sdist = build_sdist = _refuse
