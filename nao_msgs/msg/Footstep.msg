# One footstep: which foot moves, where its sole lands, and how it gets there.
# Public footstep messages disagree on the side numbers (humanoid_nav_msgs: right=0,
# vigir/IHMC: left=0), so always use the named constants.

uint8 LEFT=0
uint8 RIGHT=1

# The swing foot of this step (LEFT or RIGHT).
uint8 foot

# Target pose of the sole frame (l_sole / r_sole, REP-120) in the frame of the enclosing
# message's header (odom or map) [m, unit quaternion].
geometry_msgs/Pose pose

# Apex height of the swing trajectory above the higher of lift-off and landing [m];
# <= 0 means the walking engine's default.
float64 swing_height

# Single-support (swing) duration [s]; <= 0 means the default.
float64 step_duration

# Double-support (weight transfer) duration before this swing [s]; <= 0 means the default.
# The first step of a plan always gets the walking node's gait.start_duration instead.
float64 transfer_duration
