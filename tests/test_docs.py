"""The README and the documentation site: every Python block in them runs, the README
stays a front page, the generated references cover every config field, and the site
builds with warnings as errors (when MkDocs is installed: `pip install -e ".[docs]"`).

A block fenced as ```python runs, in a fresh namespace and an empty working folder; a
block fenced as ```python no-run is illustrative only (a fragment that needs names
from around it) and is not run."""

import dataclasses
import importlib
import importlib.util
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
FENCE = re.compile(r"^```([^\n`]*)\n(.*?)^```[ \t]*$", re.S | re.M)


def python_blocks(path):
    """(info string, code, line) of every ```python... block of a page."""
    text = path.read_text()
    return [(m.group(1).strip(), m.group(2), text.count("\n", 0, m.start()) + 1)
            for m in FENCE.finditer(text) if m.group(1).strip().startswith("python")]


RUNNABLE = [pytest.param(path, code, id=f"{path.relative_to(ROOT)}:{line}")
            for path in PAGES for info, code, line in python_blocks(path) if info == "python"]


def test_there_are_snippets_and_few_are_illustrative():
    infos = [info for path in PAGES for info, _, _ in python_blocks(path)]
    assert set(infos) <= {"python", "python no-run"}, set(infos)
    assert len(RUNNABLE) >= 5
    assert infos.count("python no-run") <= 2


@pytest.mark.parametrize("path, code", RUNNABLE)
def test_python_block_runs(path, code, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    exec(compile(code, str(path), "exec"), {"__name__": "__snippet__"})


def test_snippets_keep_their_runs_short():
    for path in PAGES:
        for info, code, line in python_blocks(path):
            for value in re.findall(r"""["']duration["']\s*:\s*([0-9.]+)""", code):
                assert float(value) <= 0.5, f"{path.name}:{line}: duration {value}"


def test_readme_is_a_front_page():
    text = (ROOT / "README.md").read_text()
    lines = text.splitlines()
    assert len(lines) <= 200
    # The title, then exactly the two commands.
    assert lines[2:6] == [
        "```bash",
        'python3 -m pip install -e ".[robots]" && python3 -m diagrams reproduce --out out',
        'python3 -m pip install -e ".[test]" && python3 -m pytest',
        "```"]
    assert not re.search(r"\b20\d\d-\d\d-\d\d\b", text)  # nothing dated
    for label in ("seed 000", "seed 001", "seed `00", "issue ", "swap matrix", "../shared"):
        assert label not in text.lower(), label
    # Links: inside the repository (and existing), or to public pages.
    for target in re.findall(r"\]\(([^)]+)\)", text):
        if target.startswith("https://"):
            continue
        path = target.split("#")[0]
        if path not in ("LICENSE", "CITATION.cff"):
            assert (ROOT / path).exists(), target


# The measurement log keeps the module paths of its day; moved.md lists the old ones.
CURRENT_PAGES = [page for page in PAGES if page.name not in ("performance.md", "moved.md")]
MODULE_PATH = re.compile(r"`((?:systems|diagrams)/[\w/]+\.(?:py|urdf))`")
MODULE_NAME = re.compile(r"`((?:systems|diagrams)(?:\.[a-z_]+)+)[`.(]")


def test_the_modules_the_pages_name_exist():
    for page in CURRENT_PAGES:
        text = page.read_text()
        for path in MODULE_PATH.findall(text):
            assert (ROOT / path).is_file(), f"{page.name}: {path}"
        for name in MODULE_NAME.findall(text):
            # A module, or a name in one (systems.objectives.secondary_objectives.Objective).
            if not is_module(name):
                module, attribute = name.rsplit(".", 1)
                assert is_module(module), f"{page.name}: {name}"
                assert hasattr(importlib.import_module(module), attribute), f"{page.name}: {name}"


def is_module(name):
    try:
        return importlib.util.find_spec(name) is not None
    except ModuleNotFoundError:
        return False


def test_scenario_reference_lists_every_field_of_every_kind():
    sys.path.insert(0, str(ROOT / "docs"))
    try:
        import gen_reference
    finally:
        sys.path.remove(str(ROOT / "docs"))
    from diagrams import KINDS

    page = gen_reference.scenario_reference()
    seen = set()
    for entry in KINDS.values():
        for cls in [entry.schema, *gen_reference.nested_classes(entry.schema, seen)]:
            if not dataclasses.is_dataclass(cls):
                continue
            assert f"{{#{cls.__name__.lower()}}}" in page, cls
            comments = gen_reference.field_comments(cls)
            for field in dataclasses.fields(cls):
                assert f"| `{field.name}` |" in page, (cls, field.name)
                assert comments.get(field.name), f"{cls.__name__}.{field.name} has no comment"
    sweep = gen_reference.sweep_reference()
    for field in dataclasses.fields(gen_reference._sweep_module().Sweep):
        assert f"| `{field.name}` |" in sweep


@pytest.mark.skipif(importlib.util.find_spec("mkdocs") is None
                    or importlib.util.find_spec("mkdocstrings") is None,
                    reason='MkDocs is not installed (pip install -e ".[docs]")')
def test_the_site_builds_with_warnings_as_errors(tmp_path):
    result = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "-q",
                             "-d", str(tmp_path / "site")], cwd=ROOT, capture_output=True,
                            text=True, timeout=300)
    assert result.returncode == 0, result.stderr[-3000:]
    assert (tmp_path / "site" / "reference" / "scenario_fields" / "index.html").is_file()
    assert (tmp_path / "site" / "api" / "index.html").is_file()
