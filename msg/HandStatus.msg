# Motor and TorqueSwitch state of the hand (channel HAND_STATE): what a BarrettHand BH8-280
# reports beside its encoders and strain gauges, and what sensor_msgs/JointState has no field
# for. Published by lcm_bridge on hand/status for every HAND_STATE sample, with the same
# header.stamp as the hand/joint_states message of that sample; a subscriber pairs the two by
# stamp. Finger index 0 = F1, 1 = F2, 2 = F3.
std_msgs/Header header
bool[3] stalled         # motor stopped at its torque limit (the worm gear holds the finger)
bool[3] breakaway       # TorqueSwitch disengaged: proximal link stopped, distal link closing
bool spread_driven      # false while the spread motor is free (backdrivable)
int16[3] strain_raw     # raw 12-bit strain-gauge reading (0..4095) behind joint_states' effort
