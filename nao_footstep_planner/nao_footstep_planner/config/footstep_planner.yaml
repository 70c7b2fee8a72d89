# ROS params file of the footstep planner node (defaults; units and meaning in
# nao_footstep_planner/params.py and docs/footstep_planner.md). The local.* parameters are
# not here: no service of the node runs the local planner.
footstep_planner:
  ros__parameters:
    foot: {x_back: -0.05, x_front: 0.1, y_inner: 0.03877, y_outer: 0.05002, separation: 0.1}
    lattice: {cell_size: 0.01, angle_bins: 64, max_cells: 40000000}
    actions:
      steps: [0.0, 0.16, 0.0, 0.08, 0.09, 0.0, -0.04, 0.09, 0.0, 0.0, 0.12, 0.0, 0.05, 0.14, 0.0,
        0.01, 0.13, -0.5, 0.015, 0.1, 0.5, 0.04, 0.12, 0.3, -0.03, 0.12, 0.5, 0.06, 0.12, 0.0, 0.04,
        0.1, 0.0, -0.02, 0.12, 0.0]
      adaptive: true
      alternatives: 8
      alternative_radius: 0.05
    reachability:
      polygon_x: [-0.04, 0.08, 0.07, 0.05, 0.0, -0.03]
      polygon_y: [0.09, 0.09, 0.12, 0.14, 0.16, 0.13]
      theta_min: -0.15
      theta_max: 0.5
      foot_clearance: 0.01
      start_tolerance: 0.06
      start_yaw_tolerance: 0.3
    cost: {step_cost: 0.01}
    collision: {terrain: auto, margin: 0.1, occupied_threshold: 50, unknown_is_obstacle: true,
      swept_check: true}
    terrain: {planarity: 0.005, step_up: 0.025, step_down: 0.025, swing_height: 0.04,
      ihm_slope: 2.0, tolerance: 0.003}
    search: {planner: arastar, heuristic: dijkstra, time_limit: 2.0, initial_epsilon: 3.0,
      epsilon_decrement: 0.1, epsilon_factor: 0.5, max_expansions: 2000000, compiled: true,
      tunnel_patience: 0.1, tunnel_slice: 0.1, tunnel_share: 0.7, tunnel_radius: 0.12,
      tunnel_yaw_bins: 3, dijkstra_resolution: 0.05, dijkstra_narrow_penalty: 10.0}
    publish_expanded: false
    warm_up: true
    transform_tolerance: 1.0
