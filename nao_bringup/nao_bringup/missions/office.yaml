# The office mission (`nao mission office`): the NAO stands in the corridor of the office, the
# footstep planner plans (from the current feet, on the office map) through the doorway into
# the south-west room, the walking node walks the plan; then across the room, turning east;
# it stands again. Headless, in lockstep, every topic recorded. The report has
# each plan's numbers (steps, cost, epsilon, planning time), how close the torso came to each
# goal, the contacts with the office's walls and furniture (none expected), and path.png in
# the map frame with the obstacles.
name: office
description: >-
  The NAO stands 1 s in the office corridor, plans and walks through the doorway into the
  south-west room (2.0, 1.9, facing south), plans and walks across the room (3.0, 1.2,
  facing east), and stands 1 s.
system: navigate          # sim (office), walking, map server, footstep planner, map -> odom
world: office
steps:
  - stand: 1.0            # s
  - goto:                 # /plan_footsteps from the current feet, then /execute_footsteps
      pose: [2.0, 1.9, -90]   # map: x [m], y [m], yaw [deg] of the feet centre
      planner: arastar        # astar | weighted_astar | arastar
      time_limit: 5.0         # s of planning (ARA*: the best plan found by then)
  - goto:
      # (back out through the doorway, turning 180 deg, took the planner more than 5 s on
      # this machine: the 2D Dijkstra heuristic knows nothing of the heading)
      pose: [3.0, 1.2, 0]
      planner: arastar
      time_limit: 5.0
  - stand: 1.0            # s after the last walk ended
timeout: 240.0            # s of wall time before the mission is abandoned
record: true              # rosbag2 bag of all topics in <run>/bag
render: true              # <run>/scene.png: the final state, rendered offscreen
