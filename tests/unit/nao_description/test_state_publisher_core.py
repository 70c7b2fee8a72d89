"""StatePublisherCore: the transforms of a joint state are those of its joints' links (as
robot_state_publisher), and a non-finite angle is refused before anything is stored."""

from __future__ import annotations

import math

import pytest

from nao_description.state_publisher import StatePublisherCore


def test_a_message_gives_the_links_of_its_own_joints():
    core = StatePublisherCore()
    assert {t[1] for t in core.update({"HeadYaw": 0.1, "HeadPitch": 0.2})} == {"Neck", "Head"}
    # a later message of other joints does not re-send the head with its old angles
    assert {t[1] for t in core.update({"LHipYawPitch": -0.3})} == {"LPelvis", "RPelvis"}
    assert core.update({"Foo": 1.0}) == []  # unknown names only: nothing
    assert core.known_joints == {"HeadYaw", "HeadPitch", "LHipYawPitch", "RHipYawPitch"}


def test_a_non_finite_angle_is_refused_and_not_kept():
    core = StatePublisherCore()
    with pytest.raises(ValueError, match="HeadYaw"):
        core.update({"HeadYaw": math.nan, "HeadPitch": 0.1})
    assert core.known_joints == frozenset()
    # the next good message works (the NaN used to stay in the cache and fail every update)
    assert {t[1] for t in core.update({"HeadPitch": 0.1})} == {"Head"}
