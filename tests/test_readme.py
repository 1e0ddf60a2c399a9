"""The README is what a new user reads in five minutes, and it says only what the code and the
documents it points to say: its configs table is generated from the configs
(tools/readme_configs.py), every number it keeps is in a document its section links to, and every
link leads to a file."""

import importlib.util
import re

import pytest

from workflow_util import REPO

pytestmark = pytest.mark.quick  # starts neither YADE nor Snakemake (tests/README.md)

README = REPO / "README.md"
MAX_LINES = 160  # about 150: five minutes of reading
# a quantity: a date, or a number with what is stuck to it (2D, 2-core) and its unit if it has one
# (24 min, 42 s, 8 packings), matched as a phrase: "23 min" is not confirmed by a "23" elsewhere
UNITS = "min|s|ms|h|%|×|CPU-s|CPU-min|m|mm|cm/s|kPa|MB|GB|packings|grains|steps|cores|lines|minutes|hours"
NUMBER = re.compile(rf"(?<![\w.\-])(?:\d{{4}}-\d{{2}}-\d{{2}}|\d+(?:[.,]\d+)*[-A-Za-z]*(?:\s+(?:{UNITS})(?![\w/-]))?)")
LINK = re.compile(r"\]\(([^)#\s]+)(?:#[^)]*)?\)")


def readme_configs():
    spec = importlib.util.spec_from_file_location("readme_configs", REPO / "tools" / "readme_configs.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def prose(text):
    """The README without its generated table, code blocks and inline code (commands and paths,
    not statements)."""
    tool = readme_configs()
    head, rest = text.split(tool.BEGIN, 1)
    text = head + rest.split(tool.END, 1)[1]
    text = re.sub(r"```.*?```", "", text, flags=re.DOTALL)
    text = "\n".join(line for line in text.splitlines() if not line.startswith("    "))
    return re.sub(r"`[^`]*`", "", text)


def sections(text):
    """(heading, body) of each `## ` section, the title's section first."""
    parts = re.split(r"^## ", text, flags=re.MULTILINE)
    return [(part.split("\n", 1)[0], part) for part in parts]


def numbers(text):
    return {" ".join(q.split()) for q in NUMBER.findall(LINK.sub("]", text))}


def mentions(text, quantity):
    """Whether `text` states `quantity` (whitespace-normalised, not as part of a longer number)."""
    pattern = r"\s+".join(re.escape(part) for part in quantity.split())
    return re.search(rf"(?<![\w.]){pattern}(?![\d])", text) is not None


def test_the_readme_is_short():
    lines = README.read_text().splitlines()
    assert len(lines) <= MAX_LINES, f"README.md has {len(lines)} lines; move the details to docs/"


def test_the_configs_table_is_generated_from_the_configs():
    tool = readme_configs()
    text = README.read_text()
    assert tool.render(text) == text, "README.md's configs table is out of date: run tools/readme_configs.py"


def test_the_table_states_each_footing_protocol_as_its_config_has_it():
    """The generated row of each config names every Case 2 scene's approach and, for until_force,
    its after_first_reach, with the schema's default where the config leaves it out."""
    from granular.config_files import load

    tool = readme_configs()
    defaults = tool.loading_defaults()
    rows = {
        line.split("|")[1].strip(): line for line in README.read_text().splitlines() if line.startswith("| `config/")
    }
    for path in sorted((REPO / "config").glob("*.yaml")):
        row = rows[f"`config/{path.name}`"]
        for scene in load(path)["scenes"].values():
            if scene["case"] != 2:
                continue
            loading = {**defaults, **scene["simulation"].get("loading", {})}
            assert f"`{loading['approach']}`" in row, (path.name, loading["approach"])
            if loading["approach"] == "until_force":
                assert f"`after_first_reach: {loading['after_first_reach']}`" in row, path.name
    default_case2 = load(REPO / "config" / "config.yaml")["scenes"]["case2"]["simulation"]["loading"]
    assert default_case2["after_first_reach"] == "hold" and "`after_first_reach: hold`" in rows["`config/config.yaml`"]


# the README and the documents its details moved to
MOVED_TO = ("docs/running.md", "docs/case2-footing.md", "docs/measurements/default-run.md")


@pytest.mark.parametrize("name", ["README.md", *MOVED_TO])
def test_every_link_leads_to_a_file(name):
    path = REPO / name
    assert name == "README.md" or name in README.read_text(), f"the README does not link {name}"
    for target in LINK.findall(path.read_text()):
        if "://" not in target:
            assert (path.parent / target).exists(), (name, target)


@pytest.mark.parametrize("heading", [h for h, _ in sections(prose(README.read_text()))])
def test_every_number_is_in_a_document_its_section_points_to(heading):
    """A number the README keeps (a time, a date, a count) must be in one of the documents its
    section links to, so that it goes stale there first, or be in the generated table."""
    text = README.read_text()
    body = dict(sections(prose(text)))[heading]
    raw = dict(sections(text))[heading]  # the links, inline code included
    linked = [REPO / t for t in LINK.findall(raw) if "://" not in t and (REPO / t).is_file()]
    texts = [p.read_text() for p in linked]
    missing = sorted(q for q in numbers(body) if not any(mentions(t, q) for t in texts))
    assert not missing, (
        f"README section {heading!r}: {missing} are in none of {[str(p.relative_to(REPO)) for p in linked]}"
    )
