# (Named ...Stamped because the core value type robust_grasp_primitive::HandCommand lives in
# the same C++ namespace as the generated messages.)
# Command for the hand's four motors, forwarded by lcm_bridge to LCM HAND_COMMAND.
# LCM utime: header.stamp when it is set (non-zero): the sim time of the sensor state this
# command answers, which is what the simulator's --lockstep mode waits for; a zero stamp gets
# the latest sim time the bridge has received.
# Arrays are indexed by finger: 0 = F1, 1 = F2, 2 = F3. finger_mode must have exactly 3
# elements; the other per-finger arrays 3, or none (= all 0). Bad commands are dropped, counted
# on /diagnostics and logged (throttled).
# Angles refer to the proximal joint (joint hand_fN_proximal_joint in the URDF); the distal
# link follows through the TorqueSwitch coupling.
std_msgs/Header header

uint8 FINGER_HOLD = 0        # stop the motor and hold (worm gear)
uint8 FINGER_POSITION = 1    # go to finger_position_rad at up to finger_velocity_rad_s
uint8 FINGER_VELOCITY = 2    # move at the signed finger_velocity_rad_s
uint8[] finger_mode
float64[] finger_position_rad       # POSITION target, 0 .. 140 deg (2.443 rad)
float64[] finger_velocity_rad_s     # VELOCITY: signed speed; POSITION: speed limit (0 = max)
float64[] finger_torque_limit_nm    # proximal motor torque limit, N m (0 = hardware max)

uint8 SPREAD_FREE = 0        # spread motor unpowered: backdrivable by contact forces
uint8 SPREAD_POSITION = 1    # drive the spread to spread_position_rad
uint8 SPREAD_HOLD = 2        # hold the current spread
uint8 spread_mode
float64 spread_position_rad  # 0 = cylindrical (F1/F2 oppose F3), pi/3 = spherical, 0 .. pi

# Lockstep batching (copied to the LCM command): the command topics that together answer the
# state at header.stamp, ANSWER_HAND | ANSWER_WRIST when a hand and a wrist command go out for
# the same control tick, so that the simulator waits for both. 0 = this command alone answers.
uint8 ANSWER_HAND = 1
uint8 ANSWER_WRIST = 2
uint8 lockstep_answer
