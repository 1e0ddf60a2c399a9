"""The codebase's habits, enforced: ruff's lint and format and snakefmt report nothing (settings in
pyproject.toml, versions pinned in requirements.lock); every rule script is glue of one shape:
main(snakemake), its log through granular.io.snakemake_job.start; no code of the workflow, the tests
or the bench edits the import path (the analysis package is installed, the YADE scripts get yade/
from their caller); the package's layers hold (import-linter's contract in pyproject.toml); and the
analysis modules do not import the Snakemake glue."""

import ast
import re
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
SCRIPTS = sorted((REPO / "workflow" / "scripts").glob("*.py"))
GRANULAR = sorted((REPO / "src" / "granular").rglob("*.py"))
GLUE = REPO / "src" / "granular" / "io" / "snakemake_job.py"
OWN_CODE = sorted(p for part in ("workflow", "tests", "bench", "tools") for p in (REPO / part).rglob("*.py")) + sorted(
    (REPO / "workflow" / "rules").glob("*.smk")
)
CHECKS = {
    "ruff check": [str(BIN / "ruff"), "check", "--no-cache", "."],
    "ruff format": [str(BIN / "ruff"), "format", "--no-cache", "--check", "--diff", "."],
    "snakefmt": [str(BIN / "snakefmt"), "--check", "--diff", "Snakefile", "workflow/rules"],
    "lint-imports": [str(BIN / "lint-imports"), "--no-cache"],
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


@pytest.mark.quick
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
    assert "start" in {_name(call.func) for call in _calls(tree)}, (
        "its log is not set up by granular.io.snakemake_job.start"
    )


def _edits_the_import_path(tree):
    """The import path touched in any way (insert, append, assignment) or site.addsitedir called."""
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name):
            if (node.value.id, node.attr) in {("sys", "path"), ("site", "addsitedir")}:
                return node.lineno
    return None


@pytest.mark.quick
@pytest.mark.parametrize("path", OWN_CODE, ids=[str(p.relative_to(REPO)) for p in OWN_CODE])
def test_no_code_edits_the_import_path(path):
    text = path.read_text()
    if path.suffix == ".smk":  # Snakemake's syntax: the Python inside it, by its tokens
        found = re.search(r"\bsys\s*\.\s*path\b|\baddsitedir\b", text)
        line = text[: found.start()].count("\n") + 1 if found else None
    else:
        line = _edits_the_import_path(ast.parse(text))
    assert line is None, f"{path.relative_to(REPO)}:{line} edits the import path (install the package instead)"


@pytest.mark.quick
def test_the_import_path_check_sees_an_edit():
    # yade/scene.py runs under Debian's Python and puts its own folder on the path (as it must)
    assert _edits_the_import_path(ast.parse((REPO / "yade" / "scene.py").read_text())) is not None
    assert _edits_the_import_path(ast.parse("import sys\nprint(sys.argv)")) is None


ANALYSIS_MODULES = [p for p in GRANULAR if p != GLUE]  # the glue itself


@pytest.mark.quick
def test_the_glue_is_among_the_modules_checked_against():
    assert GLUE in GRANULAR and len(ANALYSIS_MODULES) == len(GRANULAR) - 1


@pytest.mark.quick
@pytest.mark.parametrize("path", ANALYSIS_MODULES, ids=[str(p.relative_to(REPO)) for p in ANALYSIS_MODULES])
def test_the_analysis_modules_do_not_import_the_snakemake_glue(path):
    tree = ast.parse(path.read_text())
    imported = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            imported.add(node.module or "")
            imported.update(alias.name for alias in node.names)
        elif isinstance(node, ast.Import):
            imported.update(alias.name for alias in node.names)
    assert not {"snakemake_job", "granular.io.snakemake_job"} & imported, f"{path.name} imports the Snakemake glue"


STATS = sorted((REPO / "src" / "granular" / "stats").rglob("*.py"))


def _imports_inside_functions(tree):
    """(line, import) of every import statement inside a function."""
    return [
        (node.lineno, ast.unparse(node))
        for function in ast.walk(tree)
        if isinstance(function, (ast.FunctionDef, ast.AsyncFunctionDef))
        for node in ast.walk(function)
        if isinstance(node, (ast.Import, ast.ImportFrom))
    ]


@pytest.mark.quick
def test_the_function_import_check_sees_one():
    assert _imports_inside_functions(ast.parse("def f():\n    from granular.stats import clustered\n"))
    assert not _imports_inside_functions(ast.parse("from granular.stats import clustered\n"))


@pytest.mark.quick
@pytest.mark.parametrize("path", STATS, ids=[str(p.relative_to(REPO)) for p in STATS])
def test_no_statistics_module_imports_inside_a_function(path):
    """An import inside a function is an arrow import-linter's contracts cannot see: two of them in
    stats/clustered.py held a cycle with sample_stats together."""
    assert not _imports_inside_functions(ast.parse(path.read_text())), "move the import to the top"


def _loaded_by(module):
    """The granular modules a fresh interpreter has loaded after importing `module` alone."""
    code = f"import sys, {module}; print(' '.join(sorted(m for m in sys.modules if m.startswith('granular'))))"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr[-3000:]
    return set(result.stdout.split())


@pytest.mark.quick
def test_the_errors_over_units_import_alone_without_the_sample_statistics():
    loaded = _loaded_by("granular.stats.clustered")
    assert "granular.stats.clustered" in loaded
    assert not {m for m in loaded if m.startswith("granular.stats.sample_stats")}, loaded


@pytest.mark.quick
def test_the_sample_statistics_import_alone():
    assert "granular.stats.sample_stats.distribution_fits" in _loaded_by("granular.stats.sample_stats")


# A number of the project's own tracker ("issue" and a number, or "#" and one) leads nowhere in a
# user's clone: a document, a docstring or a comment names what was asked instead ("the Case 2
# protocol study", "the faults a cluster run meets"). Colours (#1f77b4) and HTML entities are not numbers.
WORK_ITEM = re.compile(r"\bissues?[\s_-]*#?\d+|(?<![\w&#/])#\d{1,5}\b", re.IGNORECASE)
ROOT_FILES = ("README.md", "ENVIRONMENT.md", "CITATION.cff", "Snakefile", "run.sh", "test.sh")
TEXT = {".md", ".py", ".smk", ".yaml", ".yml", ".sh", ".json", ".csv", ".rst", ".cff", ".txt", ""}
DOCUMENTED = [REPO / name for name in ROOT_FILES] + sorted(
    p
    for part in ("docs", "bench", "src", "workflow", "yade", "tests", "tools", "config", "profiles")
    for p in (REPO / part).rglob("*")
    if p.is_file() and p.suffix in TEXT and "__pycache__" not in p.parts
)


@pytest.mark.quick
@pytest.mark.parametrize("n", [34, 36, 45])
def test_the_work_item_check_sees_a_number(n):
    for text in (f"(issue {n})", f"Issue {n}:", f"branch issue{n}-band-distributions", f"see #{n}."):
        assert WORK_ITEM.search(text), text
    for text in (f"color #{n}f77b4", f"&#{n};", f"item {n}", f"{n} issues"):
        assert not WORK_ITEM.search(text), text


@pytest.mark.quick
def test_no_document_or_code_names_a_work_item_number():
    found = [
        f"{path.relative_to(REPO)}:{text[: m.start()].count(chr(10)) + 1}: {m.group(0)}"
        for path in DOCUMENTED
        for text in [path.read_text(errors="replace")]
        for m in WORK_ITEM.finditer(text)
    ]
    assert len(DOCUMENTED) > 300 and not found, "name what was asked instead of its number:\n" + "\n".join(found)
