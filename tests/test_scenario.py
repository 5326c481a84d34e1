"""Scenario files: the shipped ones are valid; malformed ones get file:line errors and exit 2."""

import subprocess
import sys
from pathlib import Path

import pytest

from conftest import cli
from nico_life.scenario import ScenarioError, load_scenario, parse_scenario

ROOT = Path(__file__).resolve().parents[1]
GOOD = """\
name: ok
seed: 1
steps: 100
events:
  - at: 10
    lock_joint: {joint: r_shoulder_z, angle_deg: 0}
"""


@pytest.mark.parametrize("path", sorted((ROOT / "scenarios").rglob("*.yaml")),
                         ids=lambda p: str(p.relative_to(ROOT / "scenarios")))
def test_shipped_scenarios_are_valid(path):
    sc = load_scenario(path)
    assert sc.name and sc.seed >= 0


@pytest.mark.parametrize("path", sorted((ROOT / "sweeps").glob("*.yaml")), ids=lambda p: p.name)
def test_shipped_sweeps_are_valid(path):
    from nico_life.sweep.spec import load_sweep

    sweep = load_sweep(path)
    assert sweep.runs and all(r.steps for r in sweep.runs)


def test_shipped_scenarios_cover_the_use_cases():
    names = {p.name for p in (ROOT / "scenarios").glob("*.yaml")}
    assert {"quickstart.yaml", "paper.yaml", "shoulder_lock.yaml", "lifelong.yaml"} <= names
    lifelong = load_scenario(ROOT / "scenarios" / "lifelong.yaml")
    assert [e.kind for e in lifelong.events][:2] == ["lock_joint", "unlock_joint"]


def test_the_benchmark_of_changes_covers_every_kind_that_changes_the_body():
    from nico_life.events import EVENT_KINDS
    from nico_life.sweep.spec import load_sweep

    sweep = load_sweep(ROOT / "sweeps" / "changes.yaml")
    kinds = {e.kind for r in sweep.runs for e in parse_scenario(r.scenario_text).events}
    assert kinds == set(EVENT_KINDS) - {"target_region", "sensor_noise"}
    assert {dict(r.point)["learning"] for r in sweep.runs} == {True, False}
    assert sorted({r.seed for r in sweep.runs}) == [1, 2, 3]


def test_parsed_values_and_defaults():
    sc = parse_scenario(GOOD, source="good.yaml")
    assert (sc.steps, sc.checkpoint_every, sc.workspace, sc.method, sc.sensing) == \
        (100, 25, "table", "maps-stereo", "senses")
    assert sc.events[0].args == {"joint": "r_shoulder_z", "angle_deg": 0.0}
    assert parse_scenario("name: forever\nseed: 0\nsteps: null\n").steps is None
    assert (sc.probe.every, sc.probe.targets) == (100, 100), "the probe is on by default"
    off = parse_scenario("name: a\nseed: 0\nsteps: 5\nprobe: {every: 0}\n")
    assert off.probe.every == 0


BAD = [
    ("missing_name.yaml", "seed: 1\nsteps: 5\n", 1, "name: required"),
    ("missing_steps.yaml", "name: a\nseed: 1\n", 1, "steps: required"),
    ("typo_key.yaml", "name: a\nseed: 1\nsteps: 5\ncheckpoint_evry: 5\n", 4, "did you mean 'checkpoint_every'"),
    ("steps_string.yaml", "name: a\nseed: 1\nsteps: many\n", 3, "steps: expected an integer"),
    ("steps_zero.yaml", "name: a\nseed: 1\nsteps: 0\n", 3, "steps: must be positive"),
    ("seed_negative.yaml", "name: a\nseed: -3\nsteps: 5\n", 2, "seed: must be >= 0"),
    ("checkpoint_zero.yaml", "name: a\nseed: 1\nsteps: 5\ncheckpoint_every: 0\n", 4, "must be positive"),
    ("bad_workspace.yaml", "name: a\nseed: 1\nsteps: 5\nworkspace: tabel\n", 4, "did you mean 'table'"),
    ("bad_babble.yaml", "name: a\nseed: 1\nsteps: 5\nschedule:\n  babble: {gaze: -1}\n", 5,
     "schedule.babble.gaze: must be >= 0"),
    ("bad_schedule_key.yaml", "name: a\nseed: 1\nsteps: 5\nschedule:\n  reach_attempt: 3\n", 5,
     "did you mean 'reach_attempts'"),
    ("zero_attempts.yaml", "name: a\nseed: 1\nsteps: 5\nschedule:\n  reach_attempts: 0\n", 5,
     "schedule.reach_attempts: must be positive"),
    ("bootstrap_float.yaml", "name: a\nseed: 1\nsteps: 5\nbootstrap: {epochs: 2.5}\n", 4,
     "bootstrap.epochs: expected an integer"),
    ("unknown_joint.yaml", GOOD.replace("r_shoulder_z", "r_shoulder_q"), 6, "did you mean 'r_shoulder_z'"),
    ("angle_out_of_range.yaml", GOOD.replace("angle_deg: 0", "angle_deg: 140"), 6,
     "outside r_shoulder_z's range"),
    ("event_after_end.yaml", GOOD.replace("at: 10", "at: 100"), 5, "after the last step"),
    ("event_two_kinds.yaml", GOOD + "    unlock_joint: {joint: r_shoulder_z}\n", 5, "exactly one of"),
    ("event_unknown_kind.yaml", "name: a\nseed: 1\nsteps: 9\nevents:\n  - at: 2\n    break_arm: {}\n", 6,
     "unknown key"),
    ("events_not_list.yaml", "name: a\nseed: 1\nsteps: 9\nevents: {at: 3}\n", 4, "expected a list"),
    ("region_short.yaml", "name: a\nseed: 1\nsteps: 9\nevents:\n  - at: 2\n    target_region: "
     "{center_cm: [1, 2], radius_cm: 5}\n", 6, "expected [x, y, z]"),
    ("noise_negative.yaml", "name: a\nseed: 1\nsteps: 9\nevents:\n  - at: 2\n    sensor_noise: "
     "{pixels: -1}\n", 6, "must be >= 0"),
    ("probe_typo.yaml", "name: a\nseed: 1\nsteps: 5\nprobe: {evry: 10}\n", 4, "did you mean 'every'"),
    ("probe_no_targets.yaml", "name: a\nseed: 1\nsteps: 5\nprobe:\n  targets: 0\n", 5,
     "probe.targets: must be positive"),
    ("probe_not_mapping.yaml", "name: a\nseed: 1\nsteps: 5\nprobe: 100\n", 4,
     "probe: expected a mapping"),
    ("not_yaml.yaml", "name: a\nseed: [1\nsteps: 5\n", 3, "(yaml)"),
    ("unsafe_tag.yaml", "name: !!python/object/apply:os.system ['echo hi']\nseed: 1\nsteps: 5\n", 1,
     "(yaml)"),
    ("a_list.yaml", "- name: a\n", 1, "expected a mapping"),
    ("empty.yaml", "", 1, "empty scenario"),
]


@pytest.mark.parametrize("name,text,line,needle", BAD, ids=[b[0] for b in BAD])
def test_malformed_scenarios_name_file_and_line(tmp_path, name, text, line, needle):
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(ScenarioError) as exc:
        load_scenario(path)
    first = exc.value.problems[0]
    assert first.startswith(f"{path}:{line}:"), exc.value.problems
    assert needle in str(exc.value), exc.value.problems
    assert all("\n" not in p for p in exc.value.problems)


# a few end to end: the command line prints them, exits 2 and creates no database
CLI_CASES = [b for b in BAD if b[0] in ("typo_key.yaml", "unsafe_tag.yaml", "angle_out_of_range.yaml",
                                         "empty.yaml")]


@pytest.mark.parametrize("name,text,line,needle", CLI_CASES, ids=[b[0] for b in CLI_CASES])
def test_malformed_scenarios_exit_2_from_the_cli(tmp_path, name, text, line, needle):
    path = tmp_path / name
    path.write_text(text)
    db = tmp_path / "never.db"
    out = cli("run", path, "--db", db)
    assert out.returncode == 2, out.stderr
    assert "Traceback" not in out.stderr
    assert f"{path}:{line}:" in out.stderr, out.stderr
    assert needle in out.stderr, out.stderr
    assert not db.exists() and not list(tmp_path.glob("never.db*")), "no database left behind"


def test_every_problem_is_reported_at_once(tmp_path):
    with pytest.raises(ScenarioError) as exc:
        parse_scenario("name: a\nseed: x\nsteps: -1\nworkspace: moon\n", source="s.yaml")
    assert len(exc.value.problems) == 3
    assert [p.split(":")[1] for p in exc.value.problems] == ["2", "3", "4"]


def test_validate_command(tmp_path):
    good = tmp_path / "good.yaml"
    good.write_text(GOOD)
    out = cli("scenario", "validate", good)
    assert out.returncode == 0 and "valid" in out.stdout
    out = cli("scenario", "validate", tmp_path / "absent.yaml")
    assert out.returncode == 2 and "no such scenario file" in out.stderr


def test_validate_imports_no_simulator_and_no_compiler(tmp_path):
    good = tmp_path / "good.yaml"
    good.write_text(GOOD)
    probe = ("import sys\nfrom nico_life.cli import main\nsys.argv = ['nico-life', 'scenario', "
             f"'validate', {str(good)!r}]\ntry:\n    main()\nexcept SystemExit as e:\n    code = e.code\n"
             "heavy = sorted({m.split('.')[0] for m in sys.modules} & {'mujoco', 'dm_control', 'numba'})\n"
             "print('heavy:', heavy, 'code:', code)")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=120)
    assert "heavy: [] code: 0" in out.stdout, (out.stdout, out.stderr)


def test_the_docs_list_every_field_as_the_table_says():
    from conftest import ROOT

    from nico_life.scenario import field_rows

    page = (ROOT / "docs" / "reference" / "scenario-fields.md").read_text()
    rows = [f"| `{path}` | {default} | {doc} |" for path, default, doc in field_rows()]
    table = "\n".join(["| field | default | what it sets |", "|---|---|---|", *rows])
    assert table in page, "docs/reference/scenario-fields.md: run python tools/docs_pages.py"
    from nico_life.events import EVENT_KINDS

    kinds = (ROOT / "docs" / "reference" / "event-kinds.md").read_text()
    assert all(f"`{kind}`" in kinds for kind in EVENT_KINDS)
    from conftest import cli

    printed = cli("scenario", "fields", "--markdown")
    assert printed.returncode == 0 and printed.stdout.startswith(table + "\n"), printed.stdout
    plain = cli("scenario", "fields").stdout.splitlines()
    assert [line.split()[0] for line in plain[:len(rows)]] == [p for p, _, _ in field_rows()]
