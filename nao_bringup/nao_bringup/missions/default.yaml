# The default mission (`nao mission` / `make mission`): the NAO stands, walks a short course
# with a turn through the walking node's /execute_footsteps action, and stands again; headless,
# in lockstep, every topic recorded. The report has the walk's numbers and two plots:
# path.png (planned footsteps vs ground truth vs leg odometry) and zmp_com.png.
name: walk
description: >-
  The NAO stands 2 s, walks 1.2 m forward, turns 90 deg left, walks 0.8 m forward
  (2 m with a turn), and stands 2 s, in the empty world.
system: mission_walk      # a system file: shipped name, package:// URI or path
world: empty              # set as the `world` parameter of the system's `sim` node
steps:                    # done in order, in sim time
  - stand: 2.0            # s (the walking controller blends into its posture in the first 1 s)
  - walk:                 # one ExecuteFootsteps goal, planned from the course (odom frame)
      course:
        - forward: 1.2    # m (negative: backward)
        - turn: 90        # deg, left (counter-clockwise) positive
        - forward: 0.8    # m; `sideways: m` (left positive) also works
      # waypoints: [[1.2, 0.0], [1.2, 0.8, 90]]   # the same as [x, y(, yaw deg)] in odom
      # m/s cap (default: the walking limit, 0.30 m/s): the default mission walks at the
      # speed of the acceptance courses; at the old 0.32 m/s limit 1 of 7 runs fell after the
      # turn
      speed: 0.25
      # turn_speed: 20    # deg/s, optional cap (default: the walking limit)
  - stand: 2.0            # s after the walk ended
timeout: 240.0            # s of wall time before the mission is abandoned
record: true              # rosbag2 bag of all topics in <run>/bag
render: true              # <run>/scene.png: the final state, rendered offscreen
