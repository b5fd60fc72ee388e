# The controller's state (source Figure 3.6), for recording and debugging.
uint8 FORWARD_EXPLORER=0
uint8 BACKWARD_EXPLORER=1
uint8 CHAIN_MEMBER_LAST=2
uint8 CHAIN_MEMBER_NOT_LAST=3
uint8 LOST_CHAIN=4
uint8 LOST_ROBOTS=5
std_msgs/Header header
uint64 step             # the step of the CameraScan this state answers [steps]
uint8 state             # one of the constants above
uint8 colour            # LedColour constant it shows
bool input_ok           # false when the wheels were stopped for stale or malformed input
string fault            # why input_ok is false; empty otherwise
