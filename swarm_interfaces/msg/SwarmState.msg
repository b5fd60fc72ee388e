# The simulator's ground truth, published once per control step.
std_msgs/Header header
uint64 step                # control step index [steps]
RobotState[] robots
geometry_msgs/Point nest   # [m]
bool has_prey
geometry_msgs/Point prey   # [m], meaningless when has_prey is false
