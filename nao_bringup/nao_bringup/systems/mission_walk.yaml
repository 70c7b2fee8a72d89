# The NAO walking in a world for missions: the simulator (lockstep), the state publisher
# (/tf of the links, /robot_description) and the walking controller that answers every
# sensor tick (/execute_footsteps, /cmd_vel, /walking/state, /odom + odom -> base_link).
# The default mission (`nao mission`) runs it; `nao up mission_walk` starts it alone.
# Walking parameters: nao_walking/config/walking.yaml (missions plan their courses with them).
name: mission_walk
description: MuJoCo NAO (lockstep) + state publisher + ZMP preview walking controller
use_sim_time: true
env:
  MUJOCO_GL: egl
nodes:
  - name: sim
    module: nao_sim.sim_node
    use_sim_time: false         # the simulator is the clock
    parameters:
      # physics starts once the walking node and the state publisher subscribe /joint_states
      - {world: empty, mode: lockstep, wait_for_subscribers: 2}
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
