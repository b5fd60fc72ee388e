# Ground truth of one robot, as the simulator knows it.
string name        # "sbot_0", ...
float64 x          # [m], world frame, nest centre at the origin
float64 y          # [m]
float64 yaw        # [rad], counter-clockwise from the world x axis
uint8 colour       # LedColour constant the robot shows
bool fault         # true when this step's command did not arrive in time (wheels stopped)
