# The controller's state (source Figure 3.6), for recording and debugging.
uint8 FORWARD_EXPLORER=0
uint8 BACKWARD_EXPLORER=1
uint8 CHAIN_MEMBER_LAST=2
uint8 CHAIN_MEMBER_NOT_LAST=3
uint8 LOST_CHAIN=4
uint8 LOST_ROBOTS=5
# Why the state changed at this step: the source's conditions (Tables 3.1, 3.2), and one more.
uint8 CONDITION_NONE=0              # the state did not change
uint8 CONDITION_JOINED=1            # P_expl->chain and exactly one chain-member detected
uint8 CONDITION_LEFT=2              # P_chain->expl and only the previous chain colour detected
uint8 CONDITION_MERGED=3            # a member of the same colour nearer than d_merge
uint8 CONDITION_CHAIN_SEEN=4        # lost: a chain-member detected
uint8 CONDITION_LOST_CHAIN=5        # no chain-member, but another robot detected
uint8 CONDITION_LOST_ROBOTS=6       # no robot detected
uint8 CONDITION_NEXT_SEEN=7         # next chain colour detected
uint8 CONDITION_NEXT_NOT_SEEN=8     # next chain colour not detected
uint8 CONDITION_NEST_SEEN=9         # nest detected
uint8 CONDITION_LINK_LOST=10        # not in the source: no link to the predecessor, t_orphan
std_msgs/Header header
uint64 step             # the step of the CameraScan this state answers [steps]
uint8 state             # one of the state constants above
uint8 colour            # LedColour constant it shows
uint8 condition         # CONDITION_* of the transition into `state` at this step
bool input_ok           # false when the wheels were stopped for stale or malformed input
string fault            # why input_ok is false; empty otherwise
