"""A minimal transform tree from /tf and /tf_static messages (tf2 is not available).

Keeps the latest transform of every child frame, with its stamp (None for /tf_static: valid
at all times), and composes chains between any two connected frames; no interpolation in
time (the planner needs the feet now, and checks with :meth:`TransformTree.lookup_stamped`
that the transforms it used are recent). Transforms are 4x4 homogeneous
matrices; ``T_a_b`` maps points in frame b into frame a. :meth:`TransformTree.set_pose` keeps
a transform as its translation and quaternion until a lookup needs its matrix (at 100 Hz /tf,
most transforms are replaced before any lookup uses them).
"""

from __future__ import annotations

import math

import numpy as np


def check_pose(translation: tuple[float, float, float],
               quaternion: tuple[float, float, float, float]) -> float:
    """The quaternion's norm; ValueError for a zero or non-finite quaternion or a non-finite
    translation."""
    x, y, z, w = quaternion
    n = math.sqrt(x * x + y * y + z * z + w * w)
    if not math.isfinite(n) or n < 1e-9:
        raise ValueError("transform with an invalid quaternion")
    if not all(math.isfinite(v) for v in translation):
        raise ValueError("transform with a non-finite translation")
    return n


def matrix(translation: tuple[float, float, float],
           quaternion: tuple[float, float, float, float]) -> np.ndarray:
    """4x4 transform from a translation [m] and a unit quaternion (x, y, z, w)."""
    n = check_pose(translation, quaternion)
    x, y, z, w = quaternion
    x, y, z, w = x / n, y / n, z / n, w / n
    t = np.eye(4)
    t[:3, :3] = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                 [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                 [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]
    t[:3, 3] = translation
    return t


def planar_pose(t: np.ndarray) -> tuple[float, float, float, float]:
    """(x, y, yaw, z) of a transform [m, rad] (yaw of its x axis in the xy plane)."""
    return float(t[0, 3]), float(t[1, 3]), math.atan2(t[1, 0], t[0, 0]), float(t[2, 3])


class TransformTree:
    """Latest parent -> child transforms; lookups compose the chain through the tree."""

    def __init__(self) -> None:
        # child -> (parent, T_parent_child or its (translation, quaternion), stamp)
        self._parent: dict[str, tuple[str, np.ndarray | tuple, float | None]] = {}

    def set(self, parent: str, child: str, t_parent_child: np.ndarray,
            stamp: float | None = None) -> None:
        """Set T_parent_child; ``stamp`` [s] of a /tf transform, None for a static one."""
        self._parent[child.lstrip("/")] = (parent.lstrip("/"), t_parent_child, stamp)

    def set_pose(self, parent: str, child: str, translation: tuple[float, float, float],
                 quaternion: tuple[float, float, float, float],
                 stamp: float | None = None) -> None:
        """Set T_parent_child from a translation [m] and a quaternion (x, y, z, w), checked
        now (ValueError as :func:`matrix`), turned into a matrix at the first lookup."""
        check_pose(translation, quaternion)
        self._parent[child.lstrip("/")] = (parent.lstrip("/"), (translation, quaternion), stamp)

    def _to_root(self, frame: str) -> tuple[list[str], list[np.ndarray], list[float | None]]:
        """Frames from ``frame`` up to its root, and the transform and stamp of each edge
        (T_parent_child, child first)."""
        chain, transforms, stamps = [frame], [], []
        while chain[-1] in self._parent and len(chain) <= len(self._parent) + 1:
            parent, t_pc, stamp = self._parent[chain[-1]]
            if isinstance(t_pc, tuple):
                t_pc = matrix(*t_pc)
                self._parent[chain[-1]] = (parent, t_pc, stamp)
            transforms.append(t_pc)
            stamps.append(stamp)
            chain.append(parent)
        return chain, transforms, stamps

    def lookup(self, target: str, source: str) -> np.ndarray:
        """T_target_source; raises LookupError if the frames are not connected."""
        return self.lookup_stamped(target, source)[0]

    def lookup_stamped(self, target: str, source: str) -> tuple[np.ndarray, list[float]]:
        """T_target_source and the stamps [s] of the /tf transforms on the chain between the
        two frames (edges above their common ancestor are not used; static ones have none).
        Raises LookupError if the frames are not connected."""
        target, source = target.lstrip("/"), source.lstrip("/")
        chain_t, edges_t, stamps_t = self._to_root(target)
        chain_s, edges_s, stamps_s = self._to_root(source)
        if chain_t[-1] != chain_s[-1]:
            known = ", ".join(sorted(set(self._parent) | {p for p, _, _ in self._parent.values()}))
            raise LookupError(f"no transform chain from '{source}' to '{target}' "
                              f"(known frames: {known or 'none'})")
        common = 0  # edges shared by both chains, counted from the root
        while (common < min(len(edges_t), len(edges_s))
               and chain_t[-2 - common] == chain_s[-2 - common]):
            common += 1
        t_ancestor_target, t_ancestor_source = np.eye(4), np.eye(4)
        for t_pc in reversed(edges_t[:len(edges_t) - common]):
            t_ancestor_target = t_ancestor_target @ t_pc
        for t_pc in reversed(edges_s[:len(edges_s) - common]):
            t_ancestor_source = t_ancestor_source @ t_pc
        used = stamps_t[:len(stamps_t) - common] + stamps_s[:len(stamps_s) - common]
        return (np.linalg.inv(t_ancestor_target) @ t_ancestor_source,
                [s for s in used if s is not None])


def quaternion_from_rpy(roll: float, pitch: float, yaw: float
                        ) -> tuple[float, float, float, float]:
    """Unit quaternion (x, y, z, w) of R = Rz(yaw) Ry(pitch) Rx(roll) [rad] (ROS fixed-axis RPY)."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return (sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy)


def apply_planar(t: np.ndarray, x: float, y: float, yaw: float, z: float = 0.0
                 ) -> tuple[float, float, float, float]:
    """A planar pose (x, y, yaw, z) [m, rad] given in frame b, expressed in frame a by
    ``t = T_a_b`` (the heading is turned by the yaw of ``t``; its tilt is ignored)."""
    p = t @ np.array([x, y, z, 1.0])
    turn = math.atan2(t[1, 0], t[0, 0])
    return float(p[0]), float(p[1]), math.remainder(yaw + turn, 2 * math.pi), float(p[2])
