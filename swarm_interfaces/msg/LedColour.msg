# What a robot's LED ring shows; the constants also code what the camera sees.
uint8 NONE=0      # nothing seen / LEDs off
uint8 BLUE=1      # chain colour 1: a chain's first member after the nest
uint8 GREEN=2     # chain colour 2
uint8 RED=3       # chain colour 3 (then BLUE again)
uint8 WHITE=4     # a robot that is not a chain-member (explorer or lost)
uint8 NEST=5      # the nest's unique colour
uint8 PREY=6      # the prey's unique colour
std_msgs/Header header
uint64 step       # control step this answers [steps] (0 when not lock-stepped)
uint8 colour      # one of the constants above
