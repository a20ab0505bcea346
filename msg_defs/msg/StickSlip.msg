# Stick-slip indicators over a sliding window of at least one torsional period.
std_msgs/Header header          # stamp = simulation time at the end of the window

uint8 STATE_NONE=0
uint8 STATE_MILD=1
uint8 STATE_SEVERE=2
uint8 STATE_FULL_STICK=3

float64 severity                # (max - min) / (2 mean) of bit rpm over the window
uint8 state                     # one of STATE_*
string state_name               # none, mild, severe, full_stick
float64 period_s                # dominant oscillation period of bit rpm, 0 if none
float64 stick_fraction          # fraction of the window with the bit at rest
float64 bit_bounce_fraction     # fraction of the window with the bit off the rock while on bottom
float64 surface_severity        # the same severity estimated from surface torque alone
float64 window_s
