# One detected speaker. Angles in radians: azimuth counter-clockwise from the array's
# forward axis (x), in (-pi, pi]; elevation 0 when not estimated.
float32 azimuth
float32 elevation
# The method's likelihood (networks) or score (baselines) of this peak, in [0, 1].
float32 likelihood
# The speaker's identity (1, 2, ...; tracking on) or 0 (a raw peak, tracking off).
uint32 track_id
# "active" (a track heard in this frame), "coasting" (a track in a pause, at its
# predicted azimuth; only with tracking.report_coasting) or "peak" (untracked).
string state
# Radians per second, counter-clockwise positive (the track's); 0 untracked.
float32 azimuth_velocity
