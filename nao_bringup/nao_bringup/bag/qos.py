"""QoS profiles in the three forms a bag tool meets, and the policies it derives from them.

* rclpy ``QoSProfile`` (also what ``get_publishers_info_by_topic`` reports): read here by
  duck typing (``.history``, ``.depth``, ``.deadline.nanoseconds``...), so no rclpy import;
  the other direction is :func:`nao_bringup.bag.recorder_node.to_rclpy_qos`.
* rosbags :class:`~rosbags.interfaces.Qos` (the value type used throughout this package).
* the rosbag2 version-9 metadata form: a map with string enums (``history: keep_last``,
  ``reliability: reliable``...) and durations as ``{sec, nsec}``; infinite is
  ``{sec: 9223372036, nsec: 854775807}`` (``RMW_DURATION_INFINITE``), 0 means "system default".

The enum integer values of rmw, rclpy and rosbags are the same, which the conversions rely on.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import yaml
from rosbags.interfaces import (
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)

from nao_bringup.yaml_errors import yaml_problem

INFINITE_NS = 2**63 - 1  # RMW_DURATION_INFINITE [ns]
RECORD_DEPTH = 1000  # keep_last depth of the recorder's subscriptions (no reader-side drops)
PLAY_DEPTH_VOLATILE = 100  # keep_last depth of playback publishers on volatile topics
PLAY_DEPTH_LATCHED = 10  # ... on transient_local topics (what a late joiner can still get)

_ENUMS: dict[str, Any] = {
    "history": QosHistory,
    "reliability": QosReliability,
    "durability": QosDurability,
    "liveliness": QosLiveliness,
}
_DURATIONS = ("deadline", "lifespan", "liveliness_lease_duration")


class QosError(ValueError):
    """A QoS value or a QoS overrides file is malformed."""


def qos_time(nanoseconds: int) -> QosTime:
    """``{sec, nsec}`` of a duration in nanoseconds (``INFINITE_NS`` stays infinite)."""
    sec, nsec = divmod(int(nanoseconds), 1_000_000_000)
    return QosTime(sec, nsec)


def qos_time_ns(value: QosTime) -> int:
    """Nanoseconds of a ``{sec, nsec}`` duration, saturated at ``INFINITE_NS``."""
    return min(value.sec * 1_000_000_000 + value.nsec, INFINITE_NS)


def make_qos(
    *,
    history: QosHistory = QosHistory.KEEP_LAST,
    depth: int = 10,
    reliability: QosReliability = QosReliability.RELIABLE,
    durability: QosDurability = QosDurability.VOLATILE,
    deadline_ns: int = 0,
    lifespan_ns: int = 0,
    liveliness: QosLiveliness = QosLiveliness.SYSTEM_DEFAULT,
    liveliness_lease_duration_ns: int = 0,
    avoid_ros_namespace_conventions: bool = False,
) -> Qos:
    """A rosbags ``Qos``; the defaults are rosbag2's ``Rosbag2QoS{}`` (reliable, volatile, 10)."""
    return Qos(history, int(depth), reliability, durability, qos_time(deadline_ns),
               qos_time(lifespan_ns), liveliness, qos_time(liveliness_lease_duration_ns),
               bool(avoid_ros_namespace_conventions))


def qos_from_profile(profile: Any) -> Qos:
    """Convert an rclpy ``QoSProfile`` (or anything with its attributes) to a ``Qos``."""
    return make_qos(
        history=QosHistory(int(profile.history)),
        depth=int(profile.depth),
        reliability=QosReliability(int(profile.reliability)),
        durability=QosDurability(int(profile.durability)),
        deadline_ns=profile.deadline.nanoseconds,
        lifespan_ns=profile.lifespan.nanoseconds,
        liveliness=QosLiveliness(int(profile.liveliness)),
        liveliness_lease_duration_ns=profile.liveliness_lease_duration.nanoseconds,
        avoid_ros_namespace_conventions=profile.avoid_ros_namespace_conventions,
    )


def qos_to_dict(qos: Qos) -> dict[str, Any]:
    """The rosbag2 v9 map of one profile (key order as rosbag2 writes it)."""
    return {
        "history": qos.history.name.lower(),
        "depth": qos.depth,
        "reliability": qos.reliability.name.lower(),
        "durability": qos.durability.name.lower(),
        "deadline": {"sec": qos.deadline.sec, "nsec": qos.deadline.nsec},
        "lifespan": {"sec": qos.lifespan.sec, "nsec": qos.lifespan.nsec},
        "liveliness": qos.liveliness.name.lower(),
        "liveliness_lease_duration": {"sec": qos.liveliness_lease_duration.sec,
                                      "nsec": qos.liveliness_lease_duration.nsec},
        "avoid_ros_namespace_conventions": qos.avoid_ros_namespace_conventions,
    }


def _enum(key: str, value: Any) -> Any:
    enum = _ENUMS[key]
    try:
        if isinstance(value, bool):
            raise KeyError(value)
        if isinstance(value, int):
            return enum(value)
        return enum.__members__[str(value).strip().upper()]
    except (KeyError, ValueError):
        names = ", ".join(m.lower() for m in enum.__members__)
        raise QosError(f"invalid {key} '{value}' (one of: {names})") from None


def _duration_ns(key: str, value: Any) -> int:
    if isinstance(value, Mapping):
        try:
            return qos_time_ns(QosTime(int(value.get("sec", 0)), int(value.get("nsec", 0))))
        except (TypeError, ValueError):
            pass
    elif isinstance(value, (int, float)) and not isinstance(value, bool):
        if value == float("inf"):
            return INFINITE_NS
        if math.isfinite(value) and value >= 0:
            return min(int(value * 1_000_000_000), INFINITE_NS)  # plain seconds
    raise QosError(f"invalid {key} '{value}' (expected {{sec: S, nsec: N}} or seconds)")


def qos_from_dict(item: Mapping[str, Any], base: Qos | None = None) -> Qos:
    """Parse one profile in the v9 form (string enums) or the v8 form (integer enums).

    Keys that are absent keep their value from ``base`` (default: :func:`make_qos`), so a
    ``--qos-profile-overrides-path`` entry may give only the policies it changes.
    """
    if not isinstance(item, Mapping):
        raise QosError(f"a QoS profile must be a map, got {type(item).__name__}")
    known = {*_ENUMS, *_DURATIONS, "depth", "avoid_ros_namespace_conventions"}
    if unknown := sorted(set(item) - known):
        raise QosError(f"unknown QoS keys {unknown} (known: {sorted(known)})")
    qos = base or make_qos()
    values: dict[str, Any] = {}
    for key in _ENUMS:
        if key in item:
            values[key] = _enum(key, item[key])
    for key in _DURATIONS:
        if key in item:
            values[key] = qos_time(_duration_ns(key, item[key]))
    if "depth" in item:
        depth = item["depth"]
        if isinstance(depth, bool) or not isinstance(depth, int) or depth < 0:
            raise QosError(f"invalid depth '{depth}' (expected an integer >= 0)")
        values["depth"] = depth
    if "avoid_ros_namespace_conventions" in item:
        values["avoid_ros_namespace_conventions"] = bool(item["avoid_ros_namespace_conventions"])
    return qos._replace(**values)


def dump_offered_qos(profiles: Iterable[Qos]) -> str:
    """YAML text of a profile list in the v9 form (the MCAP channel's metadata value)."""
    items = [qos_to_dict(q) for q in profiles]
    if not items:
        return ""
    return yaml.safe_dump(items, default_flow_style=False, sort_keys=False).strip()


def load_offered_qos(value: str | Sequence[Mapping[str, Any]] | None) -> list[Qos]:
    """Parse ``offered_qos_profiles``: a v9 list, or a YAML string (v9 or the older v8 form)."""
    if not value:
        return []
    if isinstance(value, str):
        try:
            value = yaml.safe_load(value)
        except yaml.YAMLError as error:
            raise QosError(f"offered_qos_profiles is not YAML: {error}") from None
        if not value:
            return []
    if not isinstance(value, list):
        raise QosError("offered_qos_profiles must be a list of QoS maps")
    return [qos_from_dict(item) for item in value]


def load_qos_overrides(path: str | Path) -> dict[str, Qos]:
    """Read a ros2 ``--qos-profile-overrides-path`` file: ``{topic: {policy: value, ...}}``.

    Omitted policies take rosbag2's defaults (keep_last 10, reliable, volatile). A relative
    topic name (``count``) is the recorder's and player's: ``/count`` (both run in the root
    namespace; it used to match no topic, silently).
    """
    try:
        data = yaml.safe_load(Path(path).read_text())
    except OSError as error:
        raise QosError(f"cannot read QoS overrides '{path}': {error.strerror}") from None
    except yaml.YAMLError as error:
        where, problem = yaml_problem(error)
        raise QosError(f"QoS overrides '{path}{where}' is not valid YAML: {problem}") from None
    if data is None:
        return {}
    if not isinstance(data, Mapping):
        raise QosError(f"QoS overrides '{path}' must map topic names to QoS maps")
    overrides = {}
    for topic, item in data.items():
        try:
            name = str(topic) if str(topic).startswith("/") else f"/{topic}"
            if name in overrides:
                raise QosError(f"given twice (as '{name}' and '{name[1:]}')")
            qos = overrides[name] = qos_from_dict(item)
            for key in _ENUMS:  # a value DDS may report, but no reader or writer can use
                if getattr(qos, key).name == "UNKNOWN":
                    raise QosError(f"{key} 'unknown' can not be requested")
        except QosError as error:
            raise QosError(f"QoS overrides '{path}', topic '{topic}': {error}") from None
    return overrides


def _agreed(values: Sequence[Any]) -> Any | None:
    """The common value if all are equal (and there is at least one), else ``None``."""
    return values[0] if values and all(v == values[0] for v in values) else None


def recording_qos(offers: Sequence[Qos]) -> Qos:
    """Subscription QoS that matches every offer and loses nothing it can keep.

    Reliable only if every publisher offers reliable (a reliable request does not match a
    best-effort offer); transient_local only if every publisher offers it, so latched data
    such as ``/tf_static`` is received. keep_last with a large depth.
    """
    reliable = bool(offers) and all(q.reliability == QosReliability.RELIABLE for q in offers)
    latched = bool(offers) and all(q.durability == QosDurability.TRANSIENT_LOCAL for q in offers)
    return make_qos(
        depth=RECORD_DEPTH,
        reliability=QosReliability.RELIABLE if reliable else QosReliability.BEST_EFFORT,
        durability=QosDurability.TRANSIENT_LOCAL if latched else QosDurability.VOLATILE,
    )


def playback_qos(offers: Sequence[Qos]) -> Qos:
    """Publisher QoS for playing back a topic recorded with these offered profiles.

    Like rosbag2's player: the recorded reliability and durability when all offers agree on
    them, otherwise (or with no offers) reliable + volatile. Deadline, lifespan and liveliness
    are kept when all offers agree. keep_last depth: :data:`PLAY_DEPTH_LATCHED` for
    transient_local (the recorded depth if larger), :data:`PLAY_DEPTH_VOLATILE` otherwise.
    """
    reliability = _agreed([q.reliability for q in offers])
    durability = _agreed([q.durability for q in offers])
    if reliability not in (QosReliability.RELIABLE, QosReliability.BEST_EFFORT) or \
            durability not in (QosDurability.VOLATILE, QosDurability.TRANSIENT_LOCAL):
        reliability, durability = QosReliability.RELIABLE, QosDurability.VOLATILE
    latched = durability == QosDurability.TRANSIENT_LOCAL
    recorded_depth = max((q.depth for q in offers), default=0)
    depth = max(recorded_depth, PLAY_DEPTH_LATCHED if latched else PLAY_DEPTH_VOLATILE)
    liveliness = _agreed([q.liveliness for q in offers])
    if liveliness not in (QosLiveliness.AUTOMATIC, QosLiveliness.MANUAL_BY_TOPIC):
        liveliness = QosLiveliness.SYSTEM_DEFAULT

    def agreed_ns(field: str) -> int:
        value = _agreed([getattr(q, field) for q in offers])
        return qos_time_ns(value) if value is not None else 0

    return make_qos(
        depth=depth, reliability=reliability, durability=durability,
        deadline_ns=agreed_ns("deadline"), lifespan_ns=agreed_ns("lifespan"),
        liveliness=liveliness,
        liveliness_lease_duration_ns=agreed_ns("liveliness_lease_duration"),
    )


def describe_qos(profiles: Sequence[Qos]) -> str:
    """Short text for ``info``: ``reliable/transient_local`` per distinct offer, ``;``-joined."""
    seen: list[str] = []
    for q in profiles:
        text = f"{q.reliability.name.lower()}/{q.durability.name.lower()}"
        if q.history != QosHistory.UNKNOWN and q.depth:
            text += f"/{q.history.name.lower()}({q.depth})"
        if text not in seen:
            seen.append(text)
    return "; ".join(seen) if seen else "none recorded"
