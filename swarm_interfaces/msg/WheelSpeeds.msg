# The controller's output for one control step.
std_msgs/Header header  # stamp: the stamp of the CameraScan it answers
uint64 step             # the step of the CameraScan it answers [steps]
float32 left            # left wheel ground speed [m/s], |left| <= v_max
float32 right           # right wheel ground speed [m/s], |right| <= v_max
