"""Which joints obey and which the arm keeps still: the proprioceptive record of its moves."""

import numpy as np

from nico_life.skills.tools.health import EVIDENCE, HELD_MOVES, JointHealth

JOINTS = ("a", "b", "c")


def _moves(health: JointHealth, n: int, *, rng, still: int | None = None, stuck: int | None = None):
    """``n`` moves to random poses; joint ``still`` is never commanded, ``stuck`` never follows."""
    q = np.zeros(3)
    for _ in range(n):
        command = q + rng.uniform(10, 30, 3) * rng.choice([-1, 1], 3)
        if still is not None:
            command[still] = q[still]
        after = command.copy()
        if stuck is not None:
            after[stuck] = q[stuck]
        health.observe(q, command, after)
        q = after


def test_a_joint_that_does_not_follow_its_commands_is_stuck():
    h = JointHealth(JOINTS)
    _moves(h, EVIDENCE, rng=np.random.default_rng(0), stuck=1)
    assert h.stuck() == {1: 0.0} and h.held() == {}  # held needs more evidence
    _moves(h, HELD_MOVES, rng=np.random.default_rng(1), stuck=1)
    assert h.held() == {1: 0.0}


def test_a_joint_the_moves_keep_still_is_held_not_stuck_and_moving_it_frees_it():
    h = JointHealth(JOINTS)
    rng = np.random.default_rng(2)
    _moves(h, HELD_MOVES - 1, rng=rng, still=2)
    assert h.held() == {}
    _moves(h, 1, rng=rng, still=2)
    assert h.held() == {2: 0.0} and h.stuck() == {}
    again = JointHealth(JOINTS)
    again.set_state(h.get_state())
    assert again.held() == h.held()
    _moves(h, 1, rng=rng)
    assert h.held() == {}
    older = JointHealth(JOINTS)  # a state written before held joints were kept
    state = again.get_state()
    del state["recent"]
    older.set_state(state)
    assert older.held() == {} and older.stuck() == again.stuck()
