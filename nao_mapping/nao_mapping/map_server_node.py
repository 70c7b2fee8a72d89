"""Map server: loads map files and publishes them latched, like nav2's map_server.

Parameters:
- ``yaml_filename`` (string): occupancy map YAML (nav2 format, see ``nao_mapping.map_io``);
  ``""`` publishes no ``/map``. A ``package://<pkg>/<path>`` URI is looked up in the Python
  package ``<pkg>``, e.g. ``package://nao_mapping/maps/office.yaml``.
- ``height_map_yaml`` (string): height map YAML; ``""`` publishes no ``/height_map``.
- ``frame_id`` (string, ``map``): header frame of both maps.
- ``topic_name`` (``/map``) and ``height_topic_name`` (``/height_map``).

All are read once, at start, and read-only (``param set`` is refused, not ignored); a value of
the wrong type ends the node with one line.

Both topics are reliable + transient local, depth 1, so late subscribers get the map. A file
that cannot be loaded (a :class:`~nao_mapping.map_io.MapFileError`, a ValueError) ends the
node with one line on stderr (``map_server: error: cannot start: ...``) and exit code 1.
"""

from __future__ import annotations

import sys

import rclpy
from nav_msgs.msg import OccupancyGrid
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from nao_common.lean_spin_node import spin_waking, start_node, until_shutdown
from nao_common.ros_params import declare_flat
from nao_mapping.map_io import load_height_map, load_occupancy_map, resolve_path
from nao_mapping.map_msgs import height_map_to_msg, occupancy_to_msg
from nao_msgs.msg import HeightMap

#: The parameters and their defaults (module docstring).
PARAMETERS = {"yaml_filename": "", "height_map_yaml": "", "frame_id": "map",
              "topic_name": "/map", "height_topic_name": "/height_map"}
MAP_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)


class MapServerNode(Node):
    def __init__(self) -> None:
        super().__init__("map_server")
        params = declare_flat(self, PARAMETERS)  # read once: read-only
        occupancy_file, height_file = params["yaml_filename"], params["height_map_yaml"]
        frame_id = params["frame_id"]
        topic, height_topic = params["topic_name"], params["height_topic_name"]
        if not frame_id.strip("/"):
            raise ValueError("frame_id must name a frame, not be empty")
        stamp = self.get_clock().now().to_msg()
        self._map_publishers = []
        if occupancy_file:
            grid = load_occupancy_map(resolve_path(occupancy_file))
            msg = occupancy_to_msg(grid, frame_id)
            msg.header.stamp = msg.info.map_load_time = stamp
            self._publish(OccupancyGrid, topic, msg)
            rows, cols = grid.data.shape
            self.get_logger().info(f"publishing {cols}x{rows} map at {grid.info.resolution} m "
                                   f"from '{occupancy_file}' on {topic}")
        if height_file:
            heights = load_height_map(resolve_path(height_file))
            msg = height_map_to_msg(heights, frame_id)
            msg.header.stamp = msg.info.map_load_time = stamp
            self._publish(HeightMap, height_topic, msg)
            rows, cols = heights.heights.shape
            self.get_logger().info(f"publishing {cols}x{rows} height map at "
                                   f"{heights.info.resolution} m from '{height_file}' on "
                                   f"{height_topic}")
        if not self._map_publishers:
            self.get_logger().warning("neither yaml_filename nor height_map_yaml is set: "
                                      "nothing to publish")

    def _publish(self, msg_type, topic: str, msg) -> None:
        publisher = self.create_publisher(msg_type, topic, MAP_QOS)
        publisher.publish(msg)
        self._map_publishers.append(publisher)


def main(args: list[str] | None = None) -> None:
    rclpy.init(args=args if args is not None else sys.argv)
    node = None
    code = 0
    try:
        with until_shutdown():
            node = start_node(MapServerNode, "map_server")
            if node is None:
                code = 1
            else:
                spin_waking(node)  # its only entities are latched publishers
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    sys.exit(code)


if __name__ == "__main__":
    main()
