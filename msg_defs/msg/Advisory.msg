# Advisory setpoint from a what-if map (drill-twin sweep): the nearest point of the operating window
# (stick-slip severity below the threshold) that keeps ROP highest, for the setpoint in effect.
std_msgs/Header header          # stamp = simulation time of the stick-slip indicators that triggered it

float64 recommended_rpm         # top-drive RPM setpoint, rev/min (apply on /drill_twin/cmd/rpm)
float64 recommended_wob_n       # weight on bit, N
float64 expected_severity       # the map's stick-slip severity at the recommended point
float64 expected_rop_m_h        # the map's mean ROP at the recommended point, m/h
float64 current_rpm             # the RPM setpoint in effect when the advice was made, rev/min
float64 current_wob_n           # the WOB then, N
float64 current_severity        # the twin's severity then
float64 threshold               # severity below which the map counts a point as free of stick-slip
bool in_window                  # the current setpoint is already in the operating window
string reason                   # why, in words
string map_file                 # the sweep table the advice comes from
