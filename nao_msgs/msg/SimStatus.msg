# State of the simulator, published on /sim/status (about 10 Hz of sim time).

# stamp: sim time; frame_id unused.
std_msgs/Header header

# "lockstep", "realtime" or "fast".
string mode

# Name of the world being simulated.
string world

# Control tick k of the last published sensor set, and sim time [s].
uint64 tick
float64 sim_time

# Sim time advanced per wall-clock time, averaged over the last second [1].
float64 real_time_factor

# Ticks for which no command had arrived in time (realtime/fast mode: the last command was held).
uint64 deadline_misses

# Commands rejected (NaN, unknown joint name, wrong array lengths, stale tick) and commands of
# which at least one target was clipped to the joint limits.
uint64 rejected_commands
uint64 clipped_commands
# Why the last command was rejected or clipped (empty if none was).
string last_command_error

# True when the torso is tilted more than 50 deg or lower than 0.2 m.
bool fallen

# Contact pairs "geom_a|geom_b" (unnamed geoms as "body:<body name>") active after any control
# tick since the previous /sim/status message, sorted, each once.
string[] contacts
