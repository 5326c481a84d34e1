"""Random streams: one per component, so that one more draw in one leaves every other as it was."""

import numpy as np
import pytest

from nico_life.skills.nico import build_nico
from nico_life.streams import SingleStream, Streams, as_streams
from pinned import assert_pinned


def test_streams_are_children_of_the_seed_by_name():
    a, b = Streams(7), Streams(7)
    assert a("eye") is a("eye")
    x = a("eye").random(3)
    b("babbling").random(100)  # another component draws first, and more
    np.testing.assert_array_equal(b("eye").random(3), x)
    assert not np.array_equal(Streams(8)("eye").random(3), x), "another seed, other numbers"
    assert not np.array_equal(Streams(7)("babbling").random(3), x), "another name, other numbers"
    c = Streams(7)
    c.set_state(a.get_state())
    np.testing.assert_array_equal(c("eye").random(5), a("eye").random(5))


def test_a_single_stream_is_one_generator():
    rng = np.random.default_rng(0)
    s = as_streams(rng)
    assert isinstance(s, SingleStream) and s("eye") is s("map:arm_motor") is rng
    assert as_streams(s) is s
    with pytest.raises(TypeError, match="default_rng"):
        as_streams(7)


def _after_one_more_babbling_move(streams_of):
    """Two NICOs of one seed; the second babbles one more arm move. Returns the states of the
    eye's noise, each map's and each buffer's generator, and the target pool's, for both."""
    states = []
    for extra in (0, 1):
        with build_nico(seed=3, workspace="table", method="local", epochs=1,
                        streams=streams_of()) as nico:
            nico.skills.arm.collect(nico.world, 2 + extra)
            gens = {"eye": nico.eye.rng, "targets": nico.target_poses.rng,
                    **{name: gwr._rng for name, gwr in nico.skills.maps().items()},
                    **{s.name: s.memory.rng for s in nico.skills}}
            states.append({k: g.bit_generator.state for k, g in gens.items()})
    return states


def test_one_more_babbling_move_leaves_every_other_stream_as_it_was():
    plain, more = _after_one_more_babbling_move(lambda: Streams(3))
    assert plain == more
    # the old single generator: the extra move shifts the eye's noise, every map and buffer
    plain, more = _after_one_more_babbling_move(lambda: SingleStream(np.random.default_rng(3)))
    assert plain["eye"] != more["eye"] and plain["arm_motor"] != more["arm_motor"]


# the tiny scenario's memory after 16 steps, with one stream per component (pinned when the
# streams came: a change that moves it changes what every seeded run learns; re-pin on purpose;
# re-pinned for issue 20: surprise turnovers, balls put down only at the table's height, practice
# aimed with the arm's readout and inverse restarts change what a seeded run learns)
TINY_DIGESTS = {
    "x86_64-v3 blas=Haswell numpy=2.4 mujoco=4.1 cpu=AMD EPYC":
        "3c85a3a3f34390705173a453da480310746533d4dd4c891ac6bc685677ebee5a",
    # measured with the code of cac5d8b and of 92a911c too: the same
    "x86_64-v4 blas=Haswell numpy=2.4 mujoco=4.2 cpu=AMD EPYC":
        "5724de8e94426bb8feab2af00e3557725f1ce6c0e5ca0a1d568e3d89b379f637",
}


# the tiny scenario as it reads now, sensing (pinned when senses became the default: issue 37;
# re-pinned when a put-down stopped at the first touch of a long stop, and a ball pressed against
# the table from below no longer came to rest on its top: issue 38)
TINY_SENSES_DIGESTS = {
    "x86_64-v4 blas=Haswell numpy=2.4 mujoco=4.2 cpu=AMD EPYC":
        "ca63c33188a359e8d17fa71b440efa111c47afeca32afcac0b427ad69038b366",
}


def test_the_tiny_run_learns_what_it_learnt(tiny_simulator):
    """sensing: simulator keeps what main learnt before senses came, bit for bit."""
    _, _, stats, _ = tiny_simulator
    assert_pinned(stats["digest"], TINY_DIGESTS, what="the tiny run (simulator)")


def test_the_tiny_senses_run_learns_what_it_learnt(tiny):
    _, _, stats, _ = tiny
    assert_pinned(stats["digest"], TINY_SENSES_DIGESTS, what="the tiny run (senses)")
