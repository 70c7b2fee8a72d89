# The stand mission (`nao mission stand`): the NAO stands in the default world for 10 s of sim
# time, headless, in lockstep, every topic recorded. A mission without `steps` just runs for
# its `duration` (`nao mission stand --duration 30`).
name: stand
description: The NAO holds the stand keyframe in the empty world for 10 s of sim time.
system: sim_stand         # a system file: shipped name, package:// URI or path
world: empty              # set as the `world` parameter of the system's `sim` node
duration: 10.0            # s of sim time
timeout: 120.0            # s of wall time before the mission is abandoned
record: true              # rosbag2 bag of all topics in <run>/bag
render: true              # <run>/scene.png: the final state, rendered offscreen
