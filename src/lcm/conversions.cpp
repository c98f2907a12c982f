// Core value types <-> LCM messages. The fromLcm() functions expect a message that decode()
// accepted (three fingers, consistent counts) but still bound every index, so that a message
// built by hand can at worst lose data, never read past a vector.
#include "robust_grasp_primitive/lcm/conversions.h"

#include <cmath>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <string>

namespace robust_grasp_primitive {
namespace lcm_io {
namespace {

template <class T>
T elementOr(const std::vector<T>& v, std::size_t i, T fallback) {
  return i < v.size() ? v[i] : fallback;
}

void vectorToArray(const Eigen::Vector3d& v, double out[3]) {
  for (int i = 0; i < 3; ++i) out[i] = v[i];
}

Eigen::Vector3d arrayToVector(const double in[3]) {
  return Eigen::Vector3d(in[0], in[1], in[2]);
}

}  // namespace

int64_t secondsToUtime(double time_s) {
  // llround's result is unspecified outside int64's range; saturate instead so that a bogus
  // time cannot wrap around to a plausible-looking one. NaN has no sensible utime: 0.
  constexpr double kMaxUs = 9.2e18;  // a little below 2^63 us (about 292,000 years)
  const double us = time_s * 1e6;
  if (std::isnan(us)) return 0;
  if (us >= kMaxUs) return std::numeric_limits<int64_t>::max();
  if (us <= -kMaxUs) return std::numeric_limits<int64_t>::min();
  return static_cast<int64_t>(std::llround(us));
}

// Division (not * 1e-6) is correctly rounded, so whole-microsecond times survive the round
// trip through seconds exactly for any |utime| below 2^52 (about 142 years).
double utimeToSeconds(int64_t utime) {
  return static_cast<double>(utime) / 1e6;
}

void poseToArrays(const Pose& p, double position[3], double wxyz[4]) {
  vectorToArray(p.position_m, position);
  wxyz[0] = p.orientation.w();
  wxyz[1] = p.orientation.x();
  wxyz[2] = p.orientation.y();
  wxyz[3] = p.orientation.z();
}

Pose poseFromArrays(const double position[3], const double wxyz[4]) {
  Pose p;
  p.position_m = arrayToVector(position);
  // Not normalised: a conversion must not hide a bad quaternion from Pose::isValid().
  p.orientation = Eigen::Quaterniond(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
  return p;
}

rgp_lcm::wrist_ft_t toLcm(const WristFtSample& s) {
  rgp_lcm::wrist_ft_t m;
  m.utime = secondsToUtime(s.time_s);
  vectorToArray(s.wrench.force_n, m.force_n);
  vectorToArray(s.wrench.torque_nm, m.torque_nm);
  return m;
}

WristFtSample fromLcm(const rgp_lcm::wrist_ft_t& m) {
  WristFtSample s;
  s.time_s = utimeToSeconds(m.utime);
  s.wrench.force_n = arrayToVector(m.force_n);
  s.wrench.torque_nm = arrayToVector(m.torque_nm);
  return s;
}

rgp_lcm::hand_state_t toLcm(const HandStateSample& s) {
  rgp_lcm::hand_state_t m;
  m.utime = secondsToUtime(s.time_s);
  m.spread_rad = s.spread_rad;
  m.spread_velocity_rad_s = s.spread_velocity_rad_s;
  m.spread_driven = s.spread_driven ? 1 : 0;
  m.num_fingers = kNumFingers;
  for (const FingerState& f : s.fingers) {
    m.proximal_rad.push_back(f.proximal_rad);
    m.distal_rad.push_back(f.distal_rad);
    m.proximal_velocity_rad_s.push_back(f.proximal_velocity_rad_s);
    m.distal_velocity_rad_s.push_back(f.distal_velocity_rad_s);
    m.strain_torque_nm.push_back(f.strain_torque_nm);
    m.strain_raw.push_back(f.strain_raw);
    m.breakaway.push_back(f.breakaway ? 1 : 0);
    m.stalled.push_back(f.stalled ? 1 : 0);
  }
  return m;
}

HandStateSample fromLcm(const rgp_lcm::hand_state_t& m) {
  HandStateSample s;
  s.time_s = utimeToSeconds(m.utime);
  s.spread_rad = m.spread_rad;
  s.spread_velocity_rad_s = m.spread_velocity_rad_s;
  s.spread_driven = m.spread_driven != 0;
  for (std::size_t i = 0; i < s.fingers.size(); ++i) {
    FingerState& f = s.fingers[i];
    f.proximal_rad = elementOr(m.proximal_rad, i, 0.0);
    f.distal_rad = elementOr(m.distal_rad, i, 0.0);
    f.proximal_velocity_rad_s = elementOr(m.proximal_velocity_rad_s, i, 0.0);
    f.distal_velocity_rad_s = elementOr(m.distal_velocity_rad_s, i, 0.0);
    f.strain_torque_nm = elementOr(m.strain_torque_nm, i, 0.0);
    f.strain_raw = elementOr<int16_t>(m.strain_raw, i, 0);
    f.breakaway = elementOr<int8_t>(m.breakaway, i, 0) != 0;
    f.stalled = elementOr<int8_t>(m.stalled, i, 0) != 0;
  }
  return s;
}

rgp_lcm::tactile_t toLcm(const TactileFrame& f) {
  // The LCM fields are int16: a larger grid would wrap around to a wrong but plausible size.
  constexpr int kMaxSide = std::numeric_limits<int16_t>::max();
  if (f.rows < 0 || f.cols < 0 || f.rows > kMaxSide || f.cols > kMaxSide) {
    throw std::invalid_argument("TactileFrame rows/cols out of range: " + std::to_string(f.rows) +
                                " x " + std::to_string(f.cols));
  }
  const std::size_t cells_per_finger = static_cast<std::size_t>(f.rows) * f.cols;
  for (int finger = 0; finger < kNumFingers; ++finger) {
    // Padding or cutting a grid would shift every later cell; refuse instead.
    if (f.pressure_kpa[finger].size() != cells_per_finger) {
      throw std::invalid_argument(
          "TactileFrame finger " + std::to_string(finger) + " has " +
          std::to_string(f.pressure_kpa[finger].size()) +
          " cells, expected rows * cols = " + std::to_string(cells_per_finger));
    }
  }
  rgp_lcm::tactile_t m;
  m.utime = secondsToUtime(f.time_s);
  m.num_fingers = kNumFingers;
  m.rows = static_cast<int16_t>(f.rows);
  m.cols = static_cast<int16_t>(f.cols);
  m.cell_pitch_m = static_cast<float>(f.cell_pitch_m);
  m.num_cells = static_cast<int32_t>(kNumFingers * cells_per_finger);
  m.pressure_kpa.reserve(m.num_cells);
  // Core stores finger-major grids row*cols+col; LCM flattens them as
  // (finger*rows+row)*cols+col, which is the same order when the grids are concatenated.
  for (int finger = 0; finger < kNumFingers; ++finger) {
    m.pressure_kpa.insert(m.pressure_kpa.end(), f.pressure_kpa[finger].begin(),
                          f.pressure_kpa[finger].end());
  }
  return m;
}

TactileFrame fromLcm(const rgp_lcm::tactile_t& m) {
  TactileFrame f;
  f.time_s = utimeToSeconds(m.utime);
  f.rows = m.rows > 0 ? m.rows : 0;
  f.cols = m.cols > 0 ? m.cols : 0;
  f.cell_pitch_m = m.cell_pitch_m;
  for (int finger = 0; finger < kNumFingers; ++finger) {
    std::vector<float>& grid = f.pressure_kpa[finger];
    grid.assign(static_cast<std::size_t>(f.rows) * f.cols, 0.0f);
    if (finger >= m.num_fingers) continue;
    for (int row = 0; row < f.rows; ++row) {
      for (int col = 0; col < f.cols; ++col) {
        const std::size_t flat = (static_cast<std::size_t>(finger) * f.rows + row) * f.cols + col;
        grid[static_cast<std::size_t>(row) * f.cols + col] = elementOr(m.pressure_kpa, flat, 0.0f);
      }
    }
  }
  return f;
}

rgp_lcm::hand_command_t toLcm(const HandCommand& c) {
  rgp_lcm::hand_command_t m;
  m.utime = secondsToUtime(c.time_s);
  m.num_fingers = kNumFingers;
  for (int i = 0; i < kNumFingers; ++i) {
    // The enum values are defined equal to the LCM constants (FINGER_*, SPREAD_*).
    m.finger_mode.push_back(static_cast<int8_t>(c.finger_mode[i]));
    m.finger_position_rad.push_back(c.finger_position_rad[i]);
    m.finger_velocity_rad_s.push_back(c.finger_velocity_rad_s[i]);
    m.finger_torque_limit_nm.push_back(c.finger_torque_limit_nm[i]);
  }
  m.spread_mode = static_cast<int8_t>(c.spread_mode);
  m.spread_position_rad = c.spread_position_rad;
  m.lockstep_answer = 0;  // not part of the core command; a batching sender sets it
  return m;
}

HandCommand fromLcm(const rgp_lcm::hand_command_t& m) {
  HandCommand c;
  c.time_s = utimeToSeconds(m.utime);
  for (std::size_t i = 0; i < static_cast<std::size_t>(kNumFingers); ++i) {
    // An out-of-range mode is passed through unchanged: rejecting it is the receiver's job,
    // and it can only do so if it sees the value.
    c.finger_mode[i] = static_cast<HandCommand::FingerMode>(
        elementOr<int8_t>(m.finger_mode, i, rgp_lcm::hand_command_t::FINGER_HOLD));
    c.finger_position_rad[i] = elementOr(m.finger_position_rad, i, 0.0);
    c.finger_velocity_rad_s[i] = elementOr(m.finger_velocity_rad_s, i, 0.0);
    c.finger_torque_limit_nm[i] = elementOr(m.finger_torque_limit_nm, i, 0.0);
  }
  c.spread_mode = static_cast<HandCommand::SpreadMode>(m.spread_mode);
  c.spread_position_rad = m.spread_position_rad;
  return c;
}

rgp_lcm::wrist_command_t toLcm(const WristCommand& c) {
  rgp_lcm::wrist_command_t m;
  m.utime = secondsToUtime(c.time_s);
  m.mode = static_cast<int8_t>(c.mode);
  poseToArrays(c.target, m.position_m, m.orientation_wxyz);
  vectorToArray(c.linear_velocity_m_s, m.linear_velocity_m_s);
  vectorToArray(c.angular_velocity_rad_s, m.angular_velocity_rad_s);
  m.max_linear_speed_m_s = c.max_linear_speed_m_s;
  m.max_angular_speed_rad_s = c.max_angular_speed_rad_s;
  m.lockstep_answer = 0;  // not part of the core command; a batching sender sets it
  return m;
}

WristCommand fromLcm(const rgp_lcm::wrist_command_t& m) {
  WristCommand c;
  c.time_s = utimeToSeconds(m.utime);
  c.mode = static_cast<WristCommand::Mode>(m.mode);
  c.target = poseFromArrays(m.position_m, m.orientation_wxyz);
  c.linear_velocity_m_s = arrayToVector(m.linear_velocity_m_s);
  c.angular_velocity_rad_s = arrayToVector(m.angular_velocity_rad_s);
  c.max_linear_speed_m_s = m.max_linear_speed_m_s;
  c.max_angular_speed_rad_s = m.max_angular_speed_rad_s;
  return c;
}

}  // namespace lcm_io
}  // namespace robust_grasp_primitive
