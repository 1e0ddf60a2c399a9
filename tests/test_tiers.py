"""The quick tier is marked where a reader sees it, in each test file (tests/README.md), and every
marker agrees with what its test runs (tests/tiers.py): a new test that starts neither YADE nor
Snakemake and is not marked, or a marked one that starts them, fails here."""

import pytest

import tiers

pytestmark = pytest.mark.quick  # starts neither YADE nor Snakemake (tests/README.md)


def test_every_quick_marker_agrees_with_what_its_test_runs(request):
    wrong = request.config.stash[tiers.DISAGREEMENTS]
    assert not wrong, "the quick markers disagree with what the tests run (tests/README.md):\n" + "\n".join(wrong)


def test_the_check_reads_the_names_of_nested_functions():
    module = compile("def test():\n    def helper():\n        return run_scene(1)\n    return helper\n", "<t>", "exec")
    test = next(c for c in module.co_consts if hasattr(c, "co_names"))
    assert tiers.RUNNERS & tiers.names(test) == {"run_scene"}
    assert not tiers.RUNNERS & tiers.names(compile("def test():\n    return len([1])\n", "<t>", "exec"))
