"""Read the walk's time series out of a mission bag (rosbags; no rclpy).

Messages are decoded with a rosbags type store that learns every recorded type from the
definitions stored in the bag itself, so our own types (``nao_msgs/msg/WalkingState``) decode
like the standard ones. Times are the header stamps (sim time).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from nao_bringup.bag.reader import BagError, open_bag
from nao_bringup.report.tracks import RunData, Track, WalkingTrace, yaw_from_quaternion

TRUTH_TOPIC = "/ground_truth/odom"
ODOMETRY_TOPIC = "/odom"
WALKING_TOPIC = "/walking/state"
TOPICS = (TRUTH_TOPIC, ODOMETRY_TOPIC, WALKING_TOPIC)


def _stamp(header) -> float:
    return header.stamp.sec + header.stamp.nanosec * 1e-9


def _track(rows: list[tuple[float, float, float, float]]) -> Track:
    if not rows:
        return Track.empty()
    data = np.array(sorted(rows))
    return Track(data[:, 0], data[:, 1:3], data[:, 3])


def load_run_data(bag: str | Path) -> RunData:
    """Ground truth, leg odometry and walking state from the bag (empty tracks if absent).

    Raises:
        BagError: missing or unreadable bag, or a message that does not decode.
    """
    rows: dict[str, list] = {topic: [] for topic in TOPICS}
    with open_bag(bag) as reader:
        connections = [c for c in reader.connections if c.topic in TOPICS]
        if not connections:  # rosbags reads every topic when given no connections
            return RunData(Track.empty(), Track.empty(), WalkingTrace.empty())
        store = get_typestore(Stores.ROS2_JAZZY)
        types: dict = {}
        for connection in connections:
            if connection.msgdef.data:
                types.update(get_types_from_msg(connection.msgdef.data, connection.msgtype))
        try:
            store.register({name: fields for name, fields in types.items()
                            if name not in store.fielddefs})
            for connection, _, data in reader.messages(connections=connections):
                msg = store.deserialize_cdr(bytes(data), connection.msgtype)
                rows[connection.topic].append(_row(connection.topic, msg))
        except Exception as error:  # rosbags raises many kinds on a broken definition
            raise BagError(f"cannot decode bag '{bag}': {type(error).__name__} {error}"
                           ) from None
    walking = sorted(rows[WALKING_TOPIC], key=lambda r: r[0])
    trace = WalkingTrace.empty() if not walking else WalkingTrace(
        np.array([r[0] for r in walking]), np.array([r[1] for r in walking], dtype=int),
        np.array([r[2] for r in walking], dtype=int), np.array([r[3] for r in walking]),
        np.array([r[4] for r in walking]), np.array([r[5] for r in walking]))
    return RunData(_track(rows[TRUTH_TOPIC]), _track(rows[ODOMETRY_TOPIC]), trace)


def _row(topic: str, msg) -> tuple:
    if topic == WALKING_TOPIC:
        return (_stamp(msg.header), int(msg.phase), int(msg.support_foot),
                (msg.zmp_reference.x, msg.zmp_reference.y),
                (msg.zmp_measured.x, msg.zmp_measured.y), (msg.com.x, msg.com.y, msg.com.z))
    pose = msg.pose.pose
    q = pose.orientation
    return (_stamp(msg.header), pose.position.x, pose.position.y,
            yaw_from_quaternion(q.w, q.x, q.y, q.z))
