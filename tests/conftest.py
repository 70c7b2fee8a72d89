"""Test-wide settings: every test run gets its own DDS domain on localhost only.

Set before anything imports rclpy, and inherited by every subprocess a test starts,
so concurrent test runs on one machine do not see each other's nodes.
"""

from __future__ import annotations

import os
import random

# Domains 1-200: Fast DDS ports 7400 + 250 d + ... stay below 65536 up to d = 232. Two
# concurrent runs share a domain with probability 1/200 (it happened with 1-100 and three
# runs at once: one run saw the other's map -> odom on /tf_static). The bag tests take one
# of 201-232 (tests/nodes/test_bag.py), so their `record -a` never records another test's
# topics.
os.environ.setdefault("ROS_DOMAIN_ID", str(random.SystemRandom().randint(1, 200)))
os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
os.environ.setdefault("PYTHONUNBUFFERED", "1")
os.environ.setdefault("MUJOCO_GL", "egl")  # offscreen rendering on the CPU (Mesa EGL)
