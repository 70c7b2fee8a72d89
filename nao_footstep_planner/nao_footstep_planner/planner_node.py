"""The footstep planner node.

- Service ``/plan_footsteps`` (nao_msgs/PlanFootsteps): plans from the request's soles, or from
  the current ``l_sole``/``r_sole`` of ``/tf`` + ``/tf_static`` (``use_current_feet``), to the
  goal (feet centre). A goal (and the given soles) in another frame than the map's, e.g.
  ``odom``, is moved into the map frame by ``/tf``; the plan is in the map frame. Bad
  requests (NaN, unknown planner, no map yet, start or goal off the map or in collision, no
  path, missing transforms, or /tf transforms more than ``transform_tolerance`` from now) get
  ``success: false`` and the reason (a failed plan still reports its planning time and
  expansions).
- Publishes every plan on ``/footstep_plan`` (reliable, transient local, depth 1) and its feet
  (optionally the expanded states) on ``~/markers``.
- Subscribes ``/map`` (nav_msgs/OccupancyGrid) and ``/height_map`` (nao_msgs/HeightMap),
  reliable + transient local.

Parameters: the dotted names of ``nao_footstep_planner.params.PlannerParams`` (but ``local.*``:
the aborting A* local planner is a library API, :class:`~nao_footstep_planner.local_planner.
LocalPlanner`, that no service of this node runs; ``config/footstep_planner.yaml`` lists them
with their defaults) plus ``publish_expanded`` (bool: also publish
the expanded states; such requests run in the Python search core, 5-15 times slower than the
compiled one), ``warm_up`` (bool: build every step table at start-up) and
``transform_tolerance`` (s, 1.0: how far from the node's clock the stamp of a /tf transform on
the way to the current feet may be; nav2's name). All are read once, at start: read-only.
"""

from __future__ import annotations

import math
import sys

import rclpy
from nav_msgs.msg import OccupancyGrid
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from visualization_msgs.msg import MarkerArray

from nao_common import cdr
from nao_common.dataclass_params import from_flat, to_flat
from nao_common.lean_spin_node import spin_lean, start_node, until_shutdown
from nao_common.ros_params import declare_flat
from nao_common.tf_tree import TransformTree, apply_planar, planar_pose
from nao_footstep_planner.conversions import (
    map_source,
    markers_msg,
    plan_msg,
    pose_2d,
    tf_edges_from_cdr,
)
from nao_footstep_planner.params import PlannerParams
from nao_footstep_planner.planner import FootstepPlanner, PlanRequest, PlanResult
from nao_msgs.msg import FootstepPlan, HeightMap
from nao_msgs.srv import PlanFootsteps
from tf2_msgs.msg import TFMessage

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
TF_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
TF_STATIC_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                           durability=DurabilityPolicy.TRANSIENT_LOCAL)


#: The node's own parameters beside PlannerParams' (module docstring).
NODE_DEFAULTS = {"publish_expanded": False, "warm_up": True, "transform_tolerance": 1.0}


class PlannerNode(Node):
    def __init__(self) -> None:
        super().__init__("footstep_planner")
        defaults = {name: value for name, value in to_flat(PlannerParams()).items()
                    if not name.startswith("local.")}  # no service runs the local planner
        flat = declare_flat(self, defaults)
        node_params = declare_flat(self, NODE_DEFAULTS)
        self.publish_expanded = node_params["publish_expanded"]
        warm_up = node_params["warm_up"]
        tolerance = node_params["transform_tolerance"]  # [s], as nav2's
        if (isinstance(tolerance, bool) or not isinstance(tolerance, (int, float))
                or not (math.isfinite(tolerance) and tolerance > 0)):
            raise ValueError(f"transform_tolerance must be a positive number of seconds, not "
                             f"{tolerance!r}")
        self.transform_tolerance = float(tolerance)
        params = from_flat(PlannerParams, flat)
        self.planner = FootstepPlanner(params)
        if warm_up:
            self.planner.warm_up()
        self.map_frames: dict[str, str] = {}
        self.tf = TransformTree()
        cdr.typestore()  # built now (0.1 s), not at the first /tf
        self.create_subscription(OccupancyGrid, "/map", self.on_map, LATCHED)
        self.create_subscription(HeightMap, "/height_map", self.on_height_map, LATCHED)
        # raw: rosbags reads the 100 Hz /tf 3x faster than rclpy builds its messages
        self.create_subscription(TFMessage, "/tf", self.on_tf, TF_QOS, raw=True)
        self.create_subscription(TFMessage, "/tf_static", self.on_tf_static, TF_STATIC_QOS,
                                 raw=True)
        self.pub_plan = self.create_publisher(FootstepPlan, "/footstep_plan", LATCHED)
        self.pub_markers = self.create_publisher(MarkerArray, "~/markers", 10)
        self.create_service(PlanFootsteps, "/plan_footsteps", self.on_plan)
        self.get_logger().info("footstep planner ready (waiting for /map or /height_map)")

    # --- inputs -------------------------------------------------------------------------------
    def on_map(self, msg: OccupancyGrid) -> None:
        self._set_map("2d", msg, self.planner.set_occupancy_grid)

    def on_height_map(self, msg: HeightMap) -> None:
        self._set_map("height_map", msg, self.planner.set_height_map)

    def _set_map(self, kind: str, msg, setter) -> None:
        try:
            source = map_source(msg)
            setter(source)
        except ValueError as error:
            self.get_logger().error(f"ignoring {kind} map: {error}")
            return
        except Exception as error:  # noqa: BLE001 - e.g. MemoryError: keep the old map, live on
            self.get_logger().error(f"ignoring {kind} map: it could not be set: {error!r}")
            return
        self.map_frames[kind] = msg.header.frame_id or "map"
        rows, cols = source.data.shape
        self.get_logger().info(f"{kind} map {cols}x{rows} at {source.resolution:.6g} m in "
                               f"'{self.map_frames[kind]}'")

    def on_tf(self, data: bytes, static: bool = False) -> None:
        """A serialized /tf (or /tf_static) message: each transform with its stamp (none for
        a static one: valid at all times); bad ones are skipped."""
        topic = "/tf_static" if static else "/tf"
        try:
            edges = tf_edges_from_cdr(data)
        except ValueError as error:
            self.get_logger().warning(f"{topic} message skipped: {error}",
                                      throttle_duration_sec=10.0)
            return
        for parent, child, translation, quaternion, stamp in edges:
            try:
                self.tf.set_pose(parent, child, translation, quaternion,
                                 None if static else stamp)
            except ValueError:
                continue

    def on_tf_static(self, data: bytes) -> None:
        self.on_tf(data, static=True)

    def current_feet(self, frame: str) -> list[tuple[float, float, float]]:
        """(x, y, yaw) of l_sole and r_sole in ``frame`` from /tf and /tf_static; raises
        LookupError when a chain is missing, or when a /tf transform on it is more than
        ``transform_tolerance`` [s] away from now (stale, or from before a clock reset)."""
        return [planar_pose(self.transform(frame, name))[:3] for name in ("l_sole", "r_sole")]

    def transform(self, target: str, source: str):
        """``T_target_source`` from /tf and /tf_static; LookupError when the chain is missing
        or a /tf transform on it is more than ``transform_tolerance`` [s] from now."""
        now = self.get_clock().now().nanoseconds * 1e-9
        t, stamps = self.tf.lookup_stamped(target, source)
        worst = max(stamps, key=lambda s: abs(now - s), default=now)
        if abs(now - worst) > self.transform_tolerance:
            raise LookupError(
                f"the transform from '{source}' to '{target}' is stamped {worst:.3f} s, "
                f"{now - worst:.3f} s from now ({now:.3f} s): beyond transform_tolerance "
                f"{self.transform_tolerance:g} s (is its publisher running, on this clock?)")
        return t

    # --- service ------------------------------------------------------------------------------
    def on_plan(self, request: PlanFootsteps.Request,
                response: PlanFootsteps.Response) -> PlanFootsteps.Response:
        try:
            result, frame = self._plan(request)
        except Exception as error:  # noqa: BLE001 - a request must never kill the node
            self.get_logger().error(f"planning failed unexpectedly: {error!r}")
            result, frame = PlanResult(False, f"internal error: {error!r}"), ""
        response.success, response.message = result.success, result.message
        stamp = self.get_clock().now().to_msg()
        if result.success:
            swing = (self.planner.params.terrain.swing_height
                     if result.terrain == "height_map" else 0.0)
            response.plan = plan_msg(result, frame, stamp, swing)
            self.pub_plan.publish(response.plan)
            self.pub_markers.publish(markers_msg(result, frame, stamp, self.planner.params.foot,
                                                 self.publish_expanded))
            history = ", ".join(f"{t * 1e3:.0f} ms: {c:.3f} (ε {e:.2f})"
                                for t, c, e in result.solutions)
            self.get_logger().info(
                f"{result.planner}/{result.heuristic}: {len(result.steps)} steps, cost "
                f"{result.cost:.3f}, ε {result.epsilon:.2f}, {result.expansions} expansions, "
                f"{result.planning_time * 1e3:.0f} ms [{history}]")
        else:  # the work done is reported too
            response.plan.planning_time = float(result.planning_time)
            response.plan.expanded_states = int(result.expansions)
            response.plan.planner = result.planner
            self.get_logger().warning(f"plan request failed: {result.message}")
        return response

    def _plan(self, request: PlanFootsteps.Request) -> tuple[PlanResult, str]:
        if not self.map_frames:
            return PlanResult(False, "no map received yet (waiting for /map or /height_map)"), ""
        try:
            kind = self.planner.terrain_kind()
        except ValueError as error:
            return PlanResult(False, str(error)), ""
        map_frame = self.map_frames[kind].lstrip("/")
        given = (request.goal.header.frame_id or map_frame).lstrip("/")
        frame = map_frame  # plans and markers: tf2 refuses frame ids with a leading '/'
        # the goal (and given start soles) in another frame, e.g. odom, are moved into the
        # map frame by /tf; the plan comes back in the map frame
        poses = [pose_2d(p) for p in (request.goal.pose, request.start_left.pose,
                                      request.start_right.pose)]
        if given != map_frame:
            try:
                t_map_given = self.transform(map_frame, given)
            except LookupError as error:
                return PlanResult(False, f"goal frame '{given}' is not the map frame "
                                         f"'{map_frame}' and /tf does not connect them "
                                         f"({error})"), frame
            poses = [apply_planar(t_map_given, *p)[:3] for p in poses]
        goal, feet = poses[0], poses[1:]
        if request.use_current_feet:
            try:
                feet = self.current_feet(frame)
            except LookupError as error:
                return PlanResult(False, f"use_current_feet: {error}"), frame
        plan_request = PlanRequest(feet[0], feet[1], goal,
                                   planner=request.planner,
                                   time_limit=float(request.time_limit),
                                   initial_epsilon=float(request.initial_epsilon),
                                   record_expanded=self.publish_expanded)
        return self.planner.plan(plan_request), frame


def main(args: list[str] | None = None) -> None:
    rclpy.init(args=args if args is not None else sys.argv)
    node = None
    refused = False  # the parameters were refused (not: a signal during the start)
    try:
        with until_shutdown():
            node = start_node(PlannerNode, "footstep_planner")
            refused = node is None
            if node is not None:
                # /tf (about 240 messages/s in navigate) and /clock: the light loop takes
                # them at a fraction of rclpy.spin's cost (idle there: 42 % of a core with
                # rclpy.spin, 27-31 % with this loop, 16 % with /tf raw and read by rosbags,
                # measured from /proc over 10 s)
                spin_lean(node)
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    if refused:
        sys.exit(1)


if __name__ == "__main__":
    main()
