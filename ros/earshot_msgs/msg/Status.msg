# earshotd's health, about once a second and on every state change (transient local:
# a late subscriber gets the latest at once).
std_msgs/Header header
# one of: running, recovering, device lost, stopping, stopped
string state
uint64 frames_processed
uint64 hops_dropped
uint64 xruns
float32 latency_p50_ms
float32 latency_p99_ms
# The method, and the model file when a network runs.
string model
# Which earshotd publishes ("earshotd@<host>:<pid>"): tells two instances apart.
string instance
# The microphones' health: "ok", "input silent", or the faulty channels, e.g.
# "channel 2 dead, channel 3 clipping" (0-based, in the array geometry's order; faults:
# dead, stuck, clipping, uncorrelated).
string health
# The frame the detections are in: "head" (the array's own, output.frame = head), "base"
# (the robot's base, turned by the head's joint states), or "head: " and why not the base
# when output.frame = base and no fresh joint states came, e.g. "head: no joint states on
# /joint_states".
string frame
