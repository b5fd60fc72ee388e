# The 16 lateral infra-red proximity sensors of the s-bot.
std_msgs/Header header
uint64 step             # control step index [steps]; 0 from a free-running driver
float32[] angles        # sensor directions relative to the heading [rad], counter-clockwise
float32[] activations   # normed activation A_j [1] in [0, 1]; 0 = nothing near, 1 = touching
