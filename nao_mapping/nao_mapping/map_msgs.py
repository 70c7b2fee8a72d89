"""Map data <-> ROS messages (nav_msgs/OccupancyGrid, nao_msgs/HeightMap); no rclpy."""

from __future__ import annotations

import array
import math

import numpy as np
from nav_msgs.msg import MapMetaData, OccupancyGrid

from nao_mapping.map_io import GridInfo, HeightMapData, OccupancyMap
from nao_msgs.msg import HeightMap


def grid_info_to_msg(info: GridInfo, shape: tuple[int, int]) -> MapMetaData:
    """MapMetaData for a grid of ``shape`` (rows, cols) with ``info``'s resolution and origin."""
    meta = MapMetaData()
    meta.resolution = float(info.resolution)
    meta.height, meta.width = int(shape[0]), int(shape[1])
    x, y, yaw = info.origin
    meta.origin.position.x, meta.origin.position.y = float(x), float(y)
    meta.origin.orientation.z, meta.origin.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
    return meta


def grid_info_from_msg(meta: MapMetaData) -> GridInfo:
    """Resolution and origin (x, y, yaw) of a MapMetaData (roll/pitch of the origin ignored)."""
    q = meta.origin.orientation
    yaw = math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))
    return GridInfo(float(meta.resolution),
                    (float(meta.origin.position.x), float(meta.origin.position.y), yaw))


def occupancy_to_msg(grid: OccupancyMap, frame_id: str) -> OccupancyGrid:
    """An OccupancyGrid (header stamp left zero for the caller) from an :class:`OccupancyMap`."""
    msg = OccupancyGrid()
    msg.header.frame_id = frame_id
    msg.info = grid_info_to_msg(grid.info, grid.data.shape)
    msg.data = array.array("b", np.ascontiguousarray(grid.data, np.int8).tobytes())
    return msg


def height_map_to_msg(height_map: HeightMapData, frame_id: str) -> HeightMap:
    """A nao_msgs/HeightMap (no variance) from a :class:`HeightMapData`."""
    msg = HeightMap()
    msg.header.frame_id = frame_id
    msg.info = grid_info_to_msg(height_map.info, height_map.heights.shape)
    msg.data = array.array("f", np.ascontiguousarray(height_map.heights, np.float32).tobytes())
    return msg


def occupancy_from_msg(msg: OccupancyGrid) -> OccupancyMap:
    """The inverse of :func:`occupancy_to_msg`."""
    data = np.asarray(msg.data, np.int8).reshape(msg.info.height, msg.info.width)
    return OccupancyMap(data, grid_info_from_msg(msg.info))


def height_map_from_msg(msg: HeightMap) -> HeightMapData:
    """The inverse of :func:`height_map_to_msg`."""
    heights = np.asarray(msg.data, np.float32).reshape(msg.info.height, msg.info.width)
    return HeightMapData(heights, grid_info_from_msg(msg.info))
