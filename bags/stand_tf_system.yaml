# How bags/stand_tf was made (bags/README.md): the shipped sim_stand system with the
# simulator in realtime mode, so that the Python recorder keeps up with every topic (a
# lockstep sim runs several times faster than real time here, and its recorder fell behind).
name: sim_stand_realtime
description: MuJoCo NAO (realtime) + state publisher + stand controller
use_sim_time: true
env:
  MUJOCO_GL: egl
nodes:
  - name: sim
    module: nao_sim.sim_node
    use_sim_time: false         # the simulator is the clock
    parameters:
      # physics starts once the controller and the state publisher subscribe /joint_states
      - {world: empty, mode: realtime, wait_for_subscribers: 2}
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
