# The NAO standing in a world: the simulator (lockstep), the state publisher (/tf), and the
# stand controller that answers
# every sensor tick. `nao up sim_stand` starts it; `nao mission stand` runs it.
name: sim_stand
description: MuJoCo NAO (lockstep) + state publisher + stand controller
use_sim_time: true
env:
  MUJOCO_GL: egl
nodes:
  - name: sim
    module: nao_sim.sim_node
    use_sim_time: false         # the simulator is the clock
    parameters:
      # physics starts once the controller and the state publisher subscribe /joint_states
      - {world: empty, mode: lockstep, wait_for_subscribers: 2}
    ready: {topic: /sim/status}
    required: true

  - name: state_publisher
    module: nao_description.state_publisher_node
    ready: {topic: /robot_description}
    required: true

  - name: stand_controller
    module: nao_sim.stand_controller_node
    parameters:
      - {keyframe: stand, duration: 1.0}
    ready: {topic: /joint_commands}
    required: true
