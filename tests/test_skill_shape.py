"""One shape for every skill: named experience fields, declared maps and links, and an agent
whose restored skills are whole (no rebinding), continuing exactly as the original would."""

import numpy as np
import pytest

from conftest import TINY, restored_agents
from nico_life.skills.base import Skill
from nico_life.skills.eye_hand import View
from nico_life.skills.repertoire import Repertoire
from nico_life.store import ExperienceBuffer, ExperienceLayout


def test_layout_reads_and_writes_fields_by_name():
    layout = ExperienceLayout(hand_cm=3, arm_deg=4)
    assert layout.width == 7 and layout.names == ("hand_cm", "arm_deg")
    H, Q = np.arange(6.0).reshape(2, 3), -np.arange(8.0).reshape(2, 4)
    rows = layout.join(arm_deg=Q, hand_cm=H)  # keyword order does not matter
    np.testing.assert_array_equal(rows, np.hstack([H, Q]))
    f = layout.split(rows)
    np.testing.assert_array_equal(f["hand_cm"], H)
    np.testing.assert_array_equal(f["arm_deg"], Q)
    assert layout.join(hand_cm=[], arm_deg=[]).shape == (0, 7)
    assert ExperienceLayout.from_json(layout.to_json()) == layout
    with pytest.raises(ValueError, match="expected the fields hand_cm, arm_deg"):
        layout.join(hand_cm=H)
    with pytest.raises(ValueError, match="same number of rows"):
        layout.join(hand_cm=H, arm_deg=Q[:1])
    with pytest.raises(ValueError, match="positive integer"):
        ExperienceLayout(hand_cm=0)
    buf = ExperienceBuffer(layout, rng=np.random.default_rng(0))
    buf.add(rows)
    np.testing.assert_array_equal(buf.field("arm_deg"), Q)
    with pytest.raises(ValueError, match="ExperienceLayout"):
        ExperienceBuffer(7, rng=np.random.default_rng(0))


def test_every_skill_declares_its_maps_links_and_rows():
    skills = Repertoire(rng=np.random.default_rng(0))
    assert skills.names == ("gaze", "arm", "eye_hand")
    maps = skills.maps()
    assert sum(len(s.maps()) for s in skills) == len(maps) == 5, "a map belongs to one skill"
    for skill in skills:
        assert isinstance(skill, Skill)
        assert skill.memory.layout == skill.layout
        assert skill.collect.__func__ is not Skill.collect
    for link in skills.links():
        assert link.assoc.sensory is maps[link.sensory] and link.assoc.motor is maps[link.motor]
    assert {link.name: (link.sensory, link.motor) for link in skills.links()} == {
        "gaze": ("gaze_sensory", "gaze_motor"), "arm": ("arm_sensory", "arm_motor"),
        "eye_hand": ("eye_hand_head", "arm_sensory")}
    assert skills["arm"] is skills.arm
    with pytest.raises(KeyError, match="no skill named 'legs'"):
        skills["legs"]


@pytest.mark.slow
def test_a_restored_agent_is_whole_and_continues_exactly(tmp_path):
    with restored_agents(TINY, tmp_path / "m.db", steps=2) as (first, again):
        assert again.step == first.step == 2 and again.digest() == first.digest()
        for a, b in zip(first.skills, again.skills):
            np.testing.assert_array_equal(a.memory.rows, b.memory.rows)
            assert a.get_state() == b.get_state()
        # readouts answer from the restored maps and memories, not from stale ones
        head = first.skills.eye_hand.fields(first.skills.eye_hand.memory.rows)["head_deg"][:5]
        for h in head:
            v = View(h)
            np.testing.assert_array_equal(first.skills.eye_hand.estimate(v),
                                          again.skills.eye_hand.estimate(v))
            np.testing.assert_array_equal(first.skills.arm.command(first.skills.eye_hand.estimate(v)),
                                          again.skills.arm.command(again.skills.eye_hand.estimate(v)))
        first.run_step()
        again.run_step()
        assert again.digest() == first.digest()
