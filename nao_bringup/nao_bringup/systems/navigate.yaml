# The NAO plans footsteps on a map and walks them: the simulator (lockstep) in the office, the
# state publisher, the walking controller, the map server with the world's ground-truth maps,
# the footstep planner, and a static map -> odom at the spawn pose (until localization
# publishes it). `nao up navigate`, then call /plan_footsteps (goal in `map`, use_current_feet)
# and send the returned plan to /execute_footsteps: the walking node moves it into `odom`.
name: navigate
description: MuJoCo NAO in the office + walking + map server + footstep planner
use_sim_time: true
env:
  MUJOCO_GL: egl
nodes:
  - name: sim
    module: nao_sim.sim_node
    use_sim_time: false         # the simulator is the clock
    parameters:
      - {world: office, mode: lockstep, wait_for_subscribers: 2}
    ready: {topic: /sim/status}
    required: true

  - name: state_publisher
    module: nao_description.state_publisher_node
    ready: {topic: /robot_description}
    required: true

  - name: walking
    module: nao_walking.walking_node
    parameters:
      - package://nao_walking/config/walking.yaml
    ready: {topic: /walking/state}
    required: true

  - name: map_to_odom
    module: nao_bringup.static_transform_node
    use_sim_time: false         # a static transform needs no clock (/clock cost it 11 % CPU)
    # the office spawn pose (nao_sim/worlds/office.yaml); odom starts between the soles
    parameters:
      - {frame_id: map, child_frame_id: odom, x: 1.0, y: 3.0, yaw: 0.0}
    required: true

  - name: map_server
    module: nao_mapping.map_server_node
    use_sim_time: false
    parameters:
      - {yaml_filename: package://nao_mapping/maps/office.yaml}  # the office floor is flat
    ready: {topic: /map}
    required: true

  - name: footstep_planner
    module: nao_footstep_planner.planner_node
    # sim time, as the /tf it reads the current feet from: a transform more than
    # transform_tolerance (1 s) from the planner's clock is refused as stale
    parameters:
      - package://nao_footstep_planner/config/footstep_planner.yaml
      # The planner's defaults are steps the walking node executes (inward turn 0.15 rad,
      # 1 cm between the soles) and keep 0.1 m free around each sole for the body.
      - {search: {planner: arastar, heuristic: dijkstra, time_limit: 5.0},
         collision: {terrain: 2d}}
    ready: {service: /plan_footsteps}
    # its warm-up builds every step table: about 5 s alone with the kernels `make setup`
    # compiled, more beside a starting simulator (a fresh CI clone, which also compiled the
    # kernels then, took more than 30 s)
    ready_timeout: 60.0
    required: true
