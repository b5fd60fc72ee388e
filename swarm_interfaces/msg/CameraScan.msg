# The omnidirectional camera as extracted features (source 3.3.2): per bearing, the first
# visible object's distance and colour.
std_msgs/Header header
uint64 step             # control step index of the simulator [steps]; 0 from a free-running driver
float32 angle_min       # bearing of ranges[0] [rad], 0 = straight ahead, counter-clockwise
float32 angle_increment # [rad], 2*pi/360 for the s-bot
float32 range_max       # camera sensing range d_camera [m]
float32[] ranges        # per bearing: robot centre to first visible surface [m]; +inf if none
uint8[] colours         # per bearing: LedColour constant of that object; NONE where nothing is seen
