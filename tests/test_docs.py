"""The documentation site: it builds with `mkdocs build --strict` (a broken link or a missing
reference fails), its generated pages are what the code says now, and its tutorials' code runs."""

import re
import subprocess
import sys

import pytest

from conftest import ROOT, helper_env

sys.path.insert(0, str(ROOT / "tools"))
import docs_pages  # noqa: E402

# each runs whole, in its own folder and process (a tutorial may register an event kind); the
# pandas and Gymnasium tutorials' lines run in tests/test_api.py and tests/test_env.py
TUTORIALS = ["tutorials/scenario-change.md", "tutorials/event-kind.md", "tutorials/skill.md",
             "tutorials/snapshots-forks.md", "paper.md"]


def test_the_site_builds_strict(tmp_path):
    build = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir",
                            str(tmp_path / "site")], cwd=ROOT, capture_output=True, text=True,
                           timeout=600)
    assert build.returncode == 0, build.stderr[-3000:]
    for page in ("index.html", "tutorials/event-kind/index.html", "reference/api/index.html"):
        assert (tmp_path / "site" / page).exists(), page
    api = (tmp_path / "site" / "reference" / "api" / "index.html").read_text()
    assert "nico_life.api.run" in api and "Memory" in api, "mkdocstrings rendered the API"


@pytest.mark.parametrize("page", sorted(docs_pages.PAGES))
def test_the_generated_pages_are_current(page):
    committed = (ROOT / "docs" / page).read_text()
    assert committed == docs_pages.PAGES[page](), f"docs/{page}: run python tools/docs_pages.py"


def test_every_public_name_has_a_reference_entry():
    import nico_life
    from nico_life.events import EVENT_KINDS
    from nico_life.scenario import field_rows

    api = (ROOT / "docs" / "reference" / "api.md").read_text()
    for name in nico_life.__all__:
        if name != "__version__":
            assert re.search(rf"^::: nico_life\.[\w.]*\b{name}$", api, re.M), name
    cli = (ROOT / "docs" / "reference" / "cli.md").read_text()
    from nico_life.cli.app import app

    for command in app.registered_commands:
        assert f"## `nico-life {command.name}`" in cli, command.name
    fields = (ROOT / "docs" / "reference" / "scenario-fields.md").read_text()
    assert all(f"| `{path}` |" in fields for path, _, _ in field_rows())
    kinds = (ROOT / "docs" / "reference" / "event-kinds.md").read_text()
    assert all(f"| `{kind}` |" in kinds for kind in EVENT_KINDS)


def tutorial_code(page: str) -> str:
    text = (ROOT / "docs" / page).read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert blocks, f"docs/{page} has no code"
    return "\n".join(blocks)


@pytest.mark.slow
@pytest.mark.parametrize("page", TUTORIALS)
def test_a_tutorial_runs(page, tmp_path):
    (tmp_path / "tutorial.py").write_text(tutorial_code(page))
    run = subprocess.run([sys.executable, "tutorial.py"], cwd=tmp_path, capture_output=True,
                         text=True, timeout=600, env=helper_env(MPLBACKEND="Agg"))
    assert run.returncode == 0, run.stderr[-3000:]


def test_the_scenario_files_example_is_a_valid_scenario():
    from nico_life.scenario import parse_scenario

    page = (ROOT / "docs" / "reference" / "scenarios.md").read_text()
    example = re.findall(r"```yaml\n(.*?)```", page, re.S)[0]
    sc = parse_scenario(example, source="docs/reference/scenarios.md")
    assert sc.events and sc.steps == 1500
