"""ROS messages <-> planner types (no rclpy): maps, poses, plans and markers."""

from __future__ import annotations

import math

import numpy as np
from geometry_msgs.msg import Point, Pose
from nav_msgs.msg import MapMetaData, OccupancyGrid
from visualization_msgs.msg import Marker, MarkerArray

from nao_common import cdr
from nao_footstep_planner.geometry import LEFT, FootShape
from nao_footstep_planner.params import FootParams
from nao_footstep_planner.planner import FootPose, PlanResult
from nao_footstep_planner.terrain import MapSource
from nao_msgs.msg import Footstep, FootstepPlan, HeightMap

COLOURS = {LEFT: (0.1, 0.7, 0.2), 1: (0.8, 0.2, 0.2)}  # left green, right red
SOLE_THICKNESS = 0.005  # m, marker height

TfEdge = tuple[str, str, tuple[float, float, float], tuple[float, float, float, float], float]


def tf_edges_from_cdr(data: bytes) -> list[TfEdge]:
    """(parent, child, translation [m], quaternion (x, y, z, w), stamp [s]) of each transform of
    a serialized ``tf2_msgs/TFMessage``, read by rosbags (3x faster than rclpy's messages:
    :mod:`nao_common.cdr`), which matters at /tf's 100 Hz. ValueError for a payload that is not
    a TFMessage."""
    msg = cdr.deserialize(data, cdr.TF_MESSAGE)
    edges = []
    for t in msg.transforms:
        tr, q, stamp = t.transform.translation, t.transform.rotation, t.header.stamp
        edges.append((t.header.frame_id, t.child_frame_id, (tr.x, tr.y, tr.z),
                      (q.x, q.y, q.z, q.w), stamp.sec + stamp.nanosec * 1e-9))
    return edges


def yaw_of(q) -> float:
    """Yaw [rad] of a quaternion message; NaN if it is not finite or has zero length."""
    n = q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w
    if not math.isfinite(n) or n < 1e-12:
        return math.nan
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), q.w * q.w + q.x * q.x - q.y * q.y - q.z * q.z)


def pose_2d(pose: Pose) -> tuple[float, float, float]:
    """(x, y, yaw) of a geometry_msgs/Pose (NaN yaw for a degenerate quaternion)."""
    return float(pose.position.x), float(pose.position.y), yaw_of(pose.orientation)


def _origin(info: MapMetaData) -> tuple[float, float, float]:
    q = info.origin.orientation
    yaw = 0.0 if (q.x, q.y, q.z, q.w) == (0.0, 0.0, 0.0, 0.0) else yaw_of(q)  # unset: identity
    return float(info.origin.position.x), float(info.origin.position.y), yaw


def map_source(msg: OccupancyGrid | HeightMap) -> MapSource:
    """A planner map from an OccupancyGrid or a nao_msgs/HeightMap (raises ValueError)."""
    info = msg.info
    count = int(info.width) * int(info.height)
    if count == 0 or len(msg.data) != count:
        raise ValueError(f"map data has {len(msg.data)} cells, expected {info.width} x "
                         f"{info.height}")
    if not info.resolution > 0 or not math.isfinite(info.resolution):
        raise ValueError(f"map resolution must be positive, got {info.resolution}")
    origin = _origin(info)
    if not all(math.isfinite(v) for v in origin):
        raise ValueError(f"map origin (x, y, yaw) must be finite, got {origin}")
    dtype = np.float32 if isinstance(msg, HeightMap) else np.int8
    data = np.asarray(msg.data, dtype).reshape(info.height, info.width)
    return MapSource(data, float(info.resolution), origin)


def footstep_msg(step: FootPose, swing_height: float = 0.0) -> Footstep:
    msg = Footstep()
    msg.foot = Footstep.LEFT if step.side == LEFT else Footstep.RIGHT
    msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = step.x, step.y, step.z
    msg.pose.orientation.z, msg.pose.orientation.w = math.sin(step.theta / 2), math.cos(
        step.theta / 2)
    msg.swing_height = float(swing_height)
    return msg


def plan_msg(result: PlanResult, frame_id: str, stamp, swing_height: float = 0.0) -> FootstepPlan:
    """The FootstepPlan of a successful result (header, start feet, steps and statistics)."""
    msg = FootstepPlan()
    msg.header.frame_id = frame_id
    msg.header.stamp = stamp
    if result.start_left is not None:
        msg.start_left = footstep_msg(result.start_left)
    if result.start_right is not None:
        msg.start_right = footstep_msg(result.start_right)
    msg.steps = [footstep_msg(s, swing_height) for s in result.steps]
    msg.cost = float(result.cost) if math.isfinite(result.cost) else 0.0
    msg.epsilon = float(result.epsilon) if math.isfinite(result.epsilon) else 0.0
    msg.planning_time = float(result.planning_time)
    msg.expanded_states = int(result.expansions)
    msg.planner = result.planner
    return msg


def markers_msg(result: PlanResult, frame_id: str, stamp, foot: FootParams,
                expanded: bool = False) -> MarkerArray:
    """Feet of the plan (green left, red right; start feet grey) as CUBE markers, and the
    expanded states as a POINTS marker when asked. The first marker is a DELETEALL."""
    shape = FootShape.from_params(foot)
    array = MarkerArray()
    clear = Marker()
    clear.header.frame_id = frame_id
    clear.action = Marker.DELETEALL
    array.markers.append(clear)
    feet = [(s, True) for s in (result.start_left, result.start_right) if s is not None]
    feet += [(s, False) for s in result.steps]
    for i, (step, is_start) in enumerate(feet):
        m = Marker()
        m.header.frame_id, m.header.stamp = frame_id, stamp
        m.ns, m.id, m.type, m.action = "footsteps", i, Marker.CUBE, Marker.ADD
        ox, oy = shape.centre_offset(step.side)
        c, s = math.cos(step.theta), math.sin(step.theta)
        m.pose.position.x = step.x + c * ox - s * oy
        m.pose.position.y = step.y + s * ox + c * oy
        m.pose.position.z = step.z + SOLE_THICKNESS / 2
        m.pose.orientation.z, m.pose.orientation.w = math.sin(step.theta / 2), math.cos(
            step.theta / 2)
        hx, hy = shape.half_extents
        m.scale.x, m.scale.y, m.scale.z = 2 * hx, 2 * hy, SOLE_THICKNESS
        r, g, b = (0.6, 0.6, 0.6) if is_start else COLOURS[step.side]
        m.color.r, m.color.g, m.color.b, m.color.a = r, g, b, 0.8
        array.markers.append(m)
    if expanded and result.expanded:
        m = Marker()
        m.header.frame_id, m.header.stamp = frame_id, stamp
        m.ns, m.id, m.type, m.action = "expanded", 0, Marker.POINTS, Marker.ADD
        m.scale.x = m.scale.y = 0.005
        m.color.b, m.color.a = 1.0, 0.5
        m.pose.orientation.w = 1.0
        m.points = [Point(x=p.x, y=p.y, z=p.z) for p in result.expanded]
        array.markers.append(m)
    return array
