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


def test_rendering_environment_defaults_and_a_users_own_stand():
    import os
    import subprocess
    import sys

    probe = ("import os, nico_life; a = os.environ['LP_NUM_THREADS']; "
             "nico_life.render_threads_per_core(); print(a, os.environ['LP_NUM_THREADS'], "
             "os.environ['MUJOCO_GL'])")
    env = {k: v for k, v in os.environ.items() if k not in ("LP_NUM_THREADS", "MUJOCO_GL")}
    out = subprocess.run([sys.executable, "-c", probe], env=env, capture_output=True, text=True)
    assert out.stdout.split() == ["0", str(os.cpu_count() or 1), "egl"], out.stderr
    env.update(LP_NUM_THREADS="3", MUJOCO_GL="osmesa")
    out = subprocess.run([sys.executable, "-c", probe], env=env, capture_output=True, text=True)
    assert out.stdout.split() == ["3", "3", "osmesa"], out.stderr
