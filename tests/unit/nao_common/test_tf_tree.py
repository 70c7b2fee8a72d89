"""The minimal transform tree shared by the nodes that read /tf."""

from __future__ import annotations

import math

import numpy as np
import pytest

from nao_common.tf_tree import (
    TransformTree,
    apply_planar,
    matrix,
    planar_pose,
    quaternion_from_rpy,
)


def test_transform_tree_composes_chains():
    tree = TransformTree()
    tree.set("map", "odom", matrix((1.0, 0.0, 0.0), (0, 0, math.sin(0.25), math.cos(0.25))))
    tree.set("odom", "base_link", matrix((0.5, 0.2, 0.3), (0, 0, 0, 1)))
    tree.set("base_link", "l_sole", matrix((0.0, 0.05, -0.3), (0, 0, 0, 1)))
    x, y, yaw, z = planar_pose(tree.lookup("map", "l_sole"))
    c, s = math.cos(0.5), math.sin(0.5)
    assert (x, y) == pytest.approx((1.0 + c * 0.5 - s * 0.25, s * 0.5 + c * 0.25))
    assert yaw == pytest.approx(0.5) and z == pytest.approx(0.0)
    back = tree.lookup("l_sole", "map") @ tree.lookup("map", "l_sole")
    assert np.allclose(back, np.eye(4))
    with pytest.raises(LookupError, match="no transform chain from 'r_sole' to 'map'"):
        tree.lookup("map", "r_sole")


def test_lookup_stamped_gives_the_stamps_of_the_edges_between_the_frames():
    tree = TransformTree()
    tree.set("map", "odom", matrix((1.0, 0.0, 0.0), (0, 0, 0, 1)), stamp=5.0)
    tree.set("odom", "base_link", matrix((0.5, 0.2, 0.3), (0, 0, 0.6, 0.8)), stamp=7.0)
    tree.set("base_link", "l_sole", matrix((0.0, 0.05, -0.3), (0, 0, 0, 1)))  # static
    tree.set("base_link", "r_sole", matrix((0.0, -0.05, -0.3), (0, 0, 0, 1)), stamp=9.0)
    t, stamps = tree.lookup_stamped("map", "l_sole")
    assert np.allclose(t, tree.lookup("map", "l_sole")) and sorted(stamps) == [5.0, 7.0]
    t, stamps = tree.lookup_stamped("l_sole", "r_sole")  # via base_link only
    assert np.allclose(t[:3, 3], (0.0, -0.1, 0.0)) and stamps == [9.0]
    t, stamps = tree.lookup_stamped("odom", "r_sole")
    assert np.allclose(t, np.linalg.inv(tree.lookup("map", "odom")) @ tree.lookup("map", "r_sole"))
    assert sorted(stamps) == [7.0, 9.0]
    t, stamps = tree.lookup_stamped("r_sole", "r_sole")
    assert np.allclose(t, np.eye(4)) and stamps == []


def test_quaternion_from_rpy_matches_the_rotation_matrix():
    from scipy.spatial.transform import Rotation

    for rpy in [(0.0, 0.0, 0.0), (0.1, -0.4, 2.5), (-1.2, 0.3, -0.7)]:
        expected = Rotation.from_euler("xyz", rpy).as_quat()  # extrinsic x, y, z = ROS RPY
        q = np.array(quaternion_from_rpy(*rpy))
        assert min(np.abs(q - expected).max(), np.abs(q + expected).max()) < 1e-12


def test_apply_planar_moves_and_turns_a_pose():
    t = matrix((1.0, 2.0, 0.1), quaternion_from_rpy(0.0, 0.0, math.pi / 2))
    x, y, yaw, z = apply_planar(t, 1.0, 0.0, 0.3, 0.02)
    assert (x, y, yaw, z) == pytest.approx((1.0, 3.0, 0.3 + math.pi / 2, 0.12))
    back = apply_planar(np.linalg.inv(t), x, y, yaw, z)
    assert back == pytest.approx((1.0, 0.0, 0.3, 0.02))


@pytest.mark.parametrize("translation, quaternion, reason", [
    ((0.0, math.nan, 0.0), (0.0, 0.0, 0.0, 1.0), "non-finite translation"),
    ((0.0, 0.0, math.inf), (0.0, 0.0, 0.0, 1.0), "non-finite translation"),
    ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 0.0), "invalid quaternion"),
])
def test_a_transform_that_is_not_finite_is_refused(translation, quaternion, reason):
    """A NaN /tf_static translation replaced a good map -> odom, and every map plan was then
    refused with a misleading reason."""
    with pytest.raises(ValueError, match=reason):
        matrix(translation, quaternion)
    tree = TransformTree()
    tree.set_pose("map", "odom", (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))
    with pytest.raises(ValueError, match=reason):  # refused when set, not at the lookup
        tree.set_pose("map", "odom", translation, quaternion)
    assert np.allclose(tree.lookup("map", "odom"), np.eye(4))  # the good one is kept


def test_set_pose_gives_the_same_lookups_as_set():
    """Poses kept as translation + quaternion until a lookup: same transforms and stamps."""
    edges = [("map", "odom", (1.0, 0.0, 0.0), (0, 0, math.sin(0.25), math.cos(0.25)), 5.0),
             ("odom", "base_link", (0.5, 0.2, 0.3), (0.1, 0.0, 0.6, 0.8), 7.0),
             ("base_link", "l_sole", (0.0, 0.05, -0.3), (0, 0, 0, 2.0), None)]
    lazy, eager = TransformTree(), TransformTree()
    for parent, child, translation, quaternion, stamp in edges:
        lazy.set_pose(parent, child, translation, quaternion, stamp)
        eager.set(parent, child, matrix(translation, quaternion), stamp)
    for target, source in (("map", "l_sole"), ("l_sole", "odom"), ("base_link", "map")):
        t_lazy, stamps_lazy = lazy.lookup_stamped(target, source)
        t_eager, stamps_eager = eager.lookup_stamped(target, source)
        assert np.allclose(t_lazy, t_eager) and stamps_lazy == stamps_eager
    lazy.set_pose("odom", "base_link", (0.0, 0.0, 0.0), (0, 0, 0, 1), 8.0)  # replaced
    assert np.allclose(lazy.lookup("odom", "base_link"), np.eye(4))
