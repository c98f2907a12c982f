# Fingertip pressure arrays of the hand (channel TACTILE), one rows x cols grid per finger.
#
# header.stamp: sim time of the frame. header.frame_id: the hand (palm) frame, for reference;
# each finger's grid lies in its own pad frame, named in pad_frame_ids.
#
# Layout: pressure_pa[(finger * rows + row) * cols + col]
#   finger 0 = F1, 1 = F2, 2 = F3 (same order as pad_frame_ids).
#   Pad frame (URDF links f1_pad, f2_pad, f3_pad): origin at the centre of the distal link's
#   inner (pad) face, x along the link toward the fingertip, z = the pad's outward normal
#   (toward the object), y = z cross x.
#   Cell (row, col) is centred at
#     x = (row - (rows - 1) / 2) * cell_pitch_m,  y = (col - (cols - 1) / 2) * cell_pitch_m,  z = 0
#   so row 0 is nearest the distal joint and col 0 is at the pad's -y side.
# Units: pascals (REP-103; the LCM stream carries float kPa, the bridge multiplies by 1000).
# float64, as sensor_msgs/FluidPressure: every float32 kPa value times 1000 is exact in a
# double, so kPa -> Pa -> kPa gives back the sensor's value bit for bit (float32 Pa did not:
# it lost one count on 91 of the 4096 levels, enough to change a borderline grasp).
# Values are 12-bit quantised by the sensor (about 61 Pa per count over 0..250 kPa), >= 0.
std_msgs/Header header
string[] pad_frame_ids
uint16 rows                  # cells along the distal link
uint16 cols                  # cells across it
float32 cell_pitch_m         # distance between neighbouring cell centres, m
float64[] pressure_pa        # len = len(pad_frame_ids) * rows * cols
