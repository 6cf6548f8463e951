# Lockstep (README, "Lockstep"): what a node that closes the loop reports to the simulator on
# /lockstep/ack. The simulator takes its next step only when every live reporter has processed the
# instant it asked for (`next`) and has consumed every stream it consumes as far as it was produced.
string node                 # who reports (its ROS name)
time stamp                  # the sim time up to which it has done everything [s]
time next                   # the next sim instant it must run at; zero: none (the simulator stops there for it)
string[] consumes           # the streams it consumes (e.g. quad/mocap) ...
float64[] consumed          # ... and the mark (stamp or sequence) of the last message of each it has handled
string[] produces           # the streams it publishes (e.g. quad/attitude_cmd) ...
float64[] produced          # ... and the mark of the last message of each it has published
