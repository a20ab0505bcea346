# Every output of the drill_twin core at one instant. SI units throughout (rev/min only where named rpm).
std_msgs/Header header          # stamp = simulation time

float64 hookload_n              # force in the drill line incl. block weight
float64 surface_torque_nm       # torque the top drive applies to the string
float64 top_drive_rpm
float64 bit_rpm
float64 wob_n                   # weight on bit
float64 bit_torque_nm
float64 bit_depth_m             # measured depth of the bit
float64 hole_depth_m            # measured depth of the hole bottom
float64 motor_current_a
float64 hook_position_m         # block travel, positive down
float64 hook_velocity_m_s       # positive down
float64 rop_m_s                 # rate of penetration
bool on_bottom
string model                    # fidelity rung that produced this state
