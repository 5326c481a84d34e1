"""The project's promises to a new user: the README's commands, CI, and the CLI entry point."""

from conftest import ROOT, cli


def readme_commands():
    text = (ROOT / "README.md").read_text()
    block = text.split("```bash\n", 1)[1].split("```", 1)[0]
    return [line for line in block.splitlines() if line.strip()]


def test_readme_starts_with_the_two_commands():
    head = (ROOT / "README.md").read_text().split("```bash", 1)[0]
    assert head.strip() == "# nico-life", "nothing but the title may come before the commands"
    run, test = readme_commands()
    assert "nico-life" in run and "pip install" in run
    assert "pytest" in test and "[test]" in test


def test_ci_runs_exactly_the_readme_test_command():
    ci = (ROOT / ".ci" / "run").read_text().splitlines()
    assert readme_commands()[1] in ci


def test_console_script_help():
    out = cli("--help", timeout=120)
    assert out.returncode == 0, out.stderr
    assert "NICO" in out.stdout
