# Position command for NAO joints, one message per control tick.
# Sent by the walking controller (or any motion node) to the simulator on /joint_commands.

# stamp: sim time of the sensor tick this command answers; frame_id unused.
std_msgs/Header header

# Control tick index k of the /joint_states message it answers (its stamp divided by the
# control period; /sim/status carries the same tick).
# In lockstep mode the simulator advances physics only when the command for tick k arrives.
uint64 tick

# NAOqi joint names (HeadYaw ... RAnkleRoll); positions[i] and stiffness[i] belong to name[i].
string[] name

# Target joint angles [rad], same length as name.
float64[] position

# Servo stiffness in [0, 1] per joint, as in NAOqi/LoLA (0 = limp, 1 = full gain).
# Empty means "keep each joint's current stiffness".
float64[] stiffness
