# (Named ...Stamped because the core value type robust_grasp_primitive::WristCommand lives in
# the same C++ namespace as the generated messages.)
# Target for the Cartesian arm, forwarded by lcm_bridge to LCM WRIST_COMMAND.
# Poses and twists are in the world frame (lcm_bridge ~world_frame, default "world"); the
# bridge refuses a command whose header.frame_id is set to anything else (an empty frame_id
# means world). LCM utime: header.stamp when non-zero (the sim time of the state this command
# answers, for --lockstep), else the latest sim time the bridge has received.
std_msgs/Header header

uint8 POSE = 0               # move the palm toward target_pose (bounded speed)
uint8 TWIST = 1              # move the palm with twist (world frame)
uint8 HOLD = 2               # stop where it is
uint8 mode

geometry_msgs/Pose target_pose      # POSE: world <- palm (m, unit quaternion)
geometry_msgs/Twist twist           # TWIST: m/s and rad/s, world frame
float64 max_linear_speed_m_s        # 0 = arm default; the sim clamps it to the arm's limit
float64 max_angular_speed_rad_s     # 0 = arm default; the sim clamps it to the arm's limit

# Lockstep batching, as in HandCommandStamped: ANSWER_HAND | ANSWER_WRIST when this command and
# a hand command answer the same state; 0 = this command alone answers it.
uint8 ANSWER_HAND = 1
uint8 ANSWER_WRIST = 2
uint8 lockstep_answer
