"""The codebase's habits, enforced: ruff's lint and format and snakefmt report nothing
(settings in pyproject.toml, versions pinned in requirements.lock), and every rule script is glue of
one shape: main(snakemake), its log through granular.smk.start, no sys.path edits; the physics
modules do not import the Snakemake glue."""

import ast
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
SCRIPTS = sorted((REPO / "workflow" / "scripts").glob("*.py"))
GRANULAR = sorted((REPO / "workflow" / "scripts" / "granular").glob("*.py"))
CHECKS = {
    "ruff check": [str(BIN / "ruff"), "check", "--no-cache", "."],
    "ruff format": [str(BIN / "ruff"), "format", "--no-cache", "--check", "--diff", "."],
    "snakefmt": [str(BIN / "snakefmt"), "--check", "--diff", "Snakefile", "workflow/rules"],
}


@pytest.mark.parametrize("name", CHECKS)
def test_formatter_and_linter_report_nothing(name):
    result = subprocess.run(CHECKS[name], cwd=REPO, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, (
        f"{name} found something (fix: see pyproject.toml):\n{result.stdout[-6000:]}\n{result.stderr[-3000:]}"
    )


def _calls(tree):
    return [node for node in ast.walk(tree) if isinstance(node, ast.Call)]


def _name(func):
    return func.id if isinstance(func, ast.Name) else func.attr if isinstance(func, ast.Attribute) else None


@pytest.mark.parametrize("path", SCRIPTS, ids=[p.name for p in SCRIPTS])
def test_every_rule_script_is_glue_of_one_shape(path):
    tree = ast.parse(path.read_text())
    functions = {node.name for node in tree.body if isinstance(node, ast.FunctionDef)}
    assert "main" in functions, "no main(sm)"
    last = tree.body[-1]
    assert (
        isinstance(last, ast.Expr)
        and _name(last.value.func) == "main"
        and [a.id for a in last.value.args if isinstance(a, ast.Name)] == ["snakemake"]
    ), "the script must end with main(snakemake)"
    assert "start" in {_name(call.func) for call in _calls(tree)}, "its log is not set up by granular.smk.start"
    text = path.read_text()
    assert "sys.path" not in text, "Snakemake already puts the script's folder on sys.path"


ANALYSIS_MODULES = [p for p in GRANULAR if p.name != "smk.py"]  # smk.py is the glue itself


def test_the_glue_is_among_the_modules_checked_against():
    assert "smk.py" in {p.name for p in GRANULAR} and len(ANALYSIS_MODULES) == len(GRANULAR) - 1


@pytest.mark.parametrize("path", ANALYSIS_MODULES, ids=[p.name for p in ANALYSIS_MODULES])
def test_the_analysis_modules_do_not_import_the_snakemake_glue(path):
    tree = ast.parse(path.read_text())
    imported = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            imported.add(node.module or "")
            imported.update(alias.name for alias in node.names)
        elif isinstance(node, ast.Import):
            imported.update(alias.name for alias in node.names)
    assert not {"smk", "granular.smk"} & imported, f"{path.name} imports granular/smk.py"
