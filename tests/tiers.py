"""The check behind the test tiers (tests/README.md): each test says its tier in its own file, a
`quick` marker (`pytestmark = pytest.mark.quick` for a whole file, `@pytest.mark.quick` for one
test), and this check tells whether that marker agrees with what the test runs.

A test runs something, and so is not quick, when its own code or a fixture it uses names a runner
(RUNNERS: the helpers that start YADE, Snakemake, run.sh or any subprocess), when it uses a
workflow fixture (WORKFLOW_FIXTURES: a session's shared Snakemake run), or when it is marked `slow`
(for one that runs them through a helper this check cannot see). A hand-made YADE configuration
measured in one step (an oracle: seconds) stays quick. The names are read from the compiled code
of the test and its fixtures, nested functions included."""

import pytest

WORKFLOW_FIXTURES = {"smoke_run", "studies"}
RUNNERS = {"snakemake", "run_sh", "snakemake_exe", "run_scene", "run_yade_script", "YADE", "SCENE", "subprocess"}
# the tests whose quick marker disagrees with what they run, filled while pytest collects
DISAGREEMENTS = pytest.StashKey[list]()


def names(code):
    """Every name a code object and the code nested in it use (globals, attributes, locals)."""
    found = set(code.co_names) | set(code.co_varnames)
    for const in code.co_consts:
        if hasattr(const, "co_names"):
            found |= names(const)
    return found


def runs_something(item):
    """Whether the test's own code or one of its fixtures (outside pytest's own) names a runner."""
    function = getattr(item, "function", None)
    if function is not None and RUNNERS & names(function.__code__):
        return True
    info = getattr(item, "_fixtureinfo", None)
    for name in getattr(item, "fixturenames", ()):
        for fixturedef in info.name2fixturedefs.get(name, ()) if info else ():
            code = getattr(fixturedef.func, "__code__", None)
            if code is not None and "_pytest" not in code.co_filename and RUNNERS & names(code):
                return True
    return False


def is_quick(item):
    """Whether the test starts neither YADE nor Snakemake, by what it runs (module docstring)."""
    fixtures = set(getattr(item, "fixturenames", ()))
    return not (fixtures & WORKFLOW_FIXTURES or runs_something(item) or item.get_closest_marker("slow"))


def disagreements(items):
    """'<test>: <why>' for every test whose quick marker disagrees with what it runs."""
    out = []
    for item in items:
        marked, quick = item.get_closest_marker("quick") is not None, is_quick(item)
        if marked and not quick:
            out.append(f"{item.nodeid}: marked quick, but it runs YADE, Snakemake or a subprocess (or is marked slow)")
        elif quick and not marked:
            out.append(f"{item.nodeid}: runs neither YADE nor Snakemake: mark it quick (pytest.mark.quick)")
    return out
