"""``nico-life eval`` end to end from the command line."""

import json

import pytest

from conftest import cli


@pytest.mark.slow
def test_quick_eval_writes_every_key(tmp_path):
    out = tmp_path / "table2.json"
    run = cli("eval", "--quick", "--quiet", "--json", out)
    assert run.returncode == 0, run.stderr
    assert "eye-hand (cm)" in run.stdout and "paper: median" in run.stdout
    assert "reading best" in run.stdout
    res = json.loads(out.read_text())
    stat = {"mean", "std"}
    for key in ("median_px", "min_px", "max_px"):
        assert set(res["gaze"][key]) == stat
    for key in ("median_cm", "min_cm", "max_cm"):
        assert set(res["arm"][key]) == stat
        assert set(res["eye_hand"][key]) == stat
    assert 0 <= res["eye_hand"]["success_rate"]["mean"] <= 1
    assert 0 <= res["eye_hand"]["success_1cm_rate"]["mean"] <= res["eye_hand"]["success_rate"]["mean"]
    assert "1 cm" in run.stdout
    assert 0 < res["env_change"]["ceiling"]["mean"] <= 1, "what the locked arm can reach"
    for key in ("estimate_median_cm", "arm_median_cm"):  # the eye-hand error in two
        assert res["eye_hand"][key]["mean"] > 0
    for side in ("original", "adapted"):
        assert set(res["env_change"][side]["median_cm"]) == stat
        assert 0 <= res["env_change"][side]["success_rate"]["mean"] <= 1
    assert res["workspace"] == "table" and res["method"] == "paper" and res["seeds"] == [0]
    maps = res["maps"]
    for name in ("gaze_sensory", "gaze_motor", "arm_sensory", "arm_motor", "eye_hand_head"):
        assert maps[name]["neurons"]["mean"] >= maps[name]["connected"]["mean"] > 0
    links = res["links"]
    assert set(links) == {"gaze", "arm", "eye_hand"}
    assert links["eye_hand"]["connected_motor"]["mean"] > 0  # hand positions the head links to
    assert res["seconds"]["total"] < 180  # --quick is for first contact
    assert res["reading"] == res["protocol"]["reading"] == "best"
    # the paper's counts of section V, stage by stage: each map's neurons and how many the
    # stage's own association links, beside the paper's in the table
    after = res["maps_after"]
    assert set(after) == {"gaze", "arm", "eye_hand"}
    for stage, name in (("gaze", "gaze_sensory"), ("arm", "arm_motor"), ("eye_hand", "eye_hand_head")):
        assert after[stage][name]["neurons"]["mean"] >= after[stage][name]["connected"]["mean"] > 0
    assert after["eye_hand"]["arm_motor"]["connected"] is None, "not a map the eye-hand links"
    assert "linked" in run.stdout and "5937" in run.stdout  # the arm motor map after transfer


@pytest.mark.slow
def test_eval_free_workspace_with_the_local_readout(tmp_path):
    out = tmp_path / "free.json"
    run = cli("eval", "--quick", "--quiet", "--stage", "eye-hand", "--workspace", "free",
              "--method", "local", "--trials", "30", "--seed", "3", "--json", out)
    assert run.returncode == 0, run.stderr
    res = json.loads(out.read_text())
    assert (res["workspace"], res["method"], res["seeds"]) == ("free", "local", [3])
    assert "eye_hand" in res and "gaze" not in res and "env_change" not in res
    assert 0 <= res["eye_hand"]["success_rate"]["mean"] <= 1


@pytest.mark.slow
def test_eval_stereo_from_the_command_line(tmp_path):
    out = tmp_path / "stereo.json"
    run = cli("eval", "--quick", "--quiet", "--stage", "eye-hand", "--workspace", "free",
              "--method", "stereo", "--trials", "30", "--json", out)
    assert run.returncode == 0, run.stderr
    assert "error along the line of sight (depth)" in run.stdout
    res = json.loads(out.read_text())
    assert (res["workspace"], res["method"]) == ("free", "stereo")
    assert res["maps"]["eye_hand_stereo"]["neurons"]["mean"] > 0
    assert res["links"]["eye_hand_stereo"]["links"]["mean"] > 0
    for key in ("depth_median_cm", "depth_p90_cm", "depth_bias_cm"):
        assert set(res["eye_hand"][key]) == {"mean", "std"}


@pytest.mark.slow
def test_eval_maps_stereo_with_the_correction_from_the_command_line(tmp_path):
    out = tmp_path / "maps.json"
    run = cli("eval", "--quick", "--quiet", "--stage", "eye-hand", "--workspace", "free",
              "--method", "maps-stereo", "--corrective", "--trials", "30", "--json", out)
    assert run.returncode == 0, run.stderr
    assert "with a corrective sub-movement: eye-hand median" in run.stdout
    res = json.loads(out.read_text())
    assert (res["method"], res["protocol"]["corrective"]) == ("maps-stereo", True)
    assert res["maps"]["eye_hand_stereo"]["neurons"]["mean"] > 0
    one_shot, corrected = res["eye_hand"], res["eye_hand"]["corrected"]
    assert set(corrected) == {"median_cm", "min_cm", "max_cm", "success_rate", "success_1cm_rate"}
    assert 0 <= corrected["success_rate"]["mean"] <= 1 and one_shot["median_cm"]["mean"] > 0


@pytest.mark.slow
@pytest.mark.parametrize("reading,stage,key", [
    ("arm-babbling", "arm", "arm"),
    ("arm-training", "arm", "arm"),
    ("arm-interpolated", "arm", "arm"),
    ("eye-hand-training", "eye-hand", "eye_hand"),
    ("locked-reachable", "env-change", "env_change"),
])
def test_every_reading_runs_from_the_command_line(tmp_path, reading, stage, key):
    out = tmp_path / "r.json"
    run = cli("eval", "--quick", "--quiet", "--stage", stage, "--reading", reading,
              "--trials", "20", "--json", out)
    assert run.returncode == 0, run.stderr
    assert f"reading {reading}" in run.stdout
    res = json.loads(out.read_text())
    assert res["reading"] == reading and key in res


def test_the_readings_are_listed_with_the_papers_words():
    run = cli("eval", "--readings")
    assert run.returncode == 0, run.stderr
    from nico_life.readings import CHOICES, READINGS

    for name in READINGS:
        assert name in run.stdout
    for options in CHOICES.values():
        for option, words in options.items():
            assert f"{option}: {words}" in run.stdout


def test_a_reading_changes_what_it_says_and_nothing_else():
    """The arm tested on its training samples: the same training, other targets."""
    from dataclasses import replace

    from nico_life.evaluation import QUICK_PROTOCOL, run_repeat

    small = replace(QUICK_PROTOCOL, trials=20)
    base = run_repeat(5, small, stage="arm")
    other = run_repeat(5, replace(small, reading="arm-training"), stage="arm")
    assert base["maps_after"] == other["maps_after"], "the same maps are learnt"
    assert base["arm"] != other["arm"], "tested on other targets"


def test_each_other_reading_changes_one_choice_of_the_default():
    from nico_life.readings import DEFAULT_READING, READINGS

    best = DEFAULT_READING.choices()
    for name, reading in READINGS.items():
        changed = {c for c, o in reading.choices().items() if o != best[c]}
        assert len(changed) == (0 if reading is DEFAULT_READING else 1), (name, changed)


def test_a_reading_with_an_unknown_option_names_the_options():
    from nico_life.readings import Reading

    with pytest.raises(ValueError, match="arm_targets must be one of configurations, babbling"):
        Reading("x", "y", arm_targets="moon")


@pytest.mark.parametrize("args,needle", [
    (("--stage", "legs"), "--stage"),
    (("--workspace", "moon"), "--workspace"),
    (("--method", "magic"), "--method"),
    (("--reading", "loose"), "--reading"),
])
def test_bad_options_exit_2(args, needle):
    run = cli("eval", "--quick", *args)
    assert run.returncode == 2
    assert needle in run.stderr and "Traceback" not in run.stderr
