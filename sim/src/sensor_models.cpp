#include "sensor_models.h"

#include <algorithm>
#include <cmath>

namespace robust_grasp_primitive {
namespace sim {

double SensorNoise::gaussian(double sigma) {
  if (sigma <= 0.0) return 0.0;
  std::normal_distribution<double> d(0.0, sigma);
  return d(engine_);
}

double SensorNoise::uniform(double bound) {
  if (bound <= 0.0) return 0.0;
  std::uniform_real_distribution<double> d(-bound, bound);
  return d(engine_);
}

double quantize(double value, double resolution) {
  if (resolution <= 0.0) return value;
  return std::round(value / resolution) * resolution;
}

void FtSensorModel::resetBias(SensorNoise& noise) {
  bias_ = Wrench{};
  if (!p_.noise) return;
  for (int i = 0; i < 3; ++i) {
    bias_.force_n[i] = noise.uniform(p_.ft_force_bias_n);
    bias_.torque_nm[i] = noise.uniform(p_.ft_torque_bias_nm);
  }
}

Wrench FtSensorModel::measure(const Wrench& truth, SensorNoise& noise) const {
  if (!p_.noise) return truth;
  Wrench w;
  for (int i = 0; i < 3; ++i) {
    w.force_n[i] =
        quantize(truth.force_n[i] + bias_.force_n[i] + noise.gaussian(p_.ft_force_noise_n),
                 p_.ft_force_resolution_n);
    w.torque_nm[i] =
        quantize(truth.torque_nm[i] + bias_.torque_nm[i] + noise.gaussian(p_.ft_torque_noise_nm),
                 p_.ft_torque_resolution_nm);
  }
  return w;
}

void StrainGaugeModel::resetBias(SensorNoise& noise) {
  for (double& o : offset_counts_) o = p_.noise ? noise.uniform(p_.strain_bias_counts) : 0.0;
}

int16_t StrainGaugeModel::measure(int finger, double true_torque_nm, SensorNoise& noise,
                                  double* torque_nm) const {
  double counts = p_.strain_zero_counts + true_torque_nm * p_.strain_counts_per_nm;
  if (p_.noise) counts += offset_counts_[finger] + noise.gaussian(p_.strain_noise_counts);
  if (!p_.noise) {
    // Noise off: the ideal gauge, unquantised, so tests can check the mechanics exactly.
    if (torque_nm) *torque_nm = true_torque_nm;
    return static_cast<int16_t>(std::clamp(std::lround(counts), 0L, 4095L));
  }
  const long raw = std::clamp(std::lround(counts), 0L, 4095L);
  if (torque_nm) *torque_nm = (raw - p_.strain_zero_counts) / p_.strain_counts_per_nm;
  return static_cast<int16_t>(raw);
}

TactileModel::TactileModel(const SensorParams& p, const HandGeometry& g) : p_(p) {
  // The grid is centred on the distal pad.
  along0_ = 0.5 * (g.distal_length_m - p_.tactile_rows * p_.tactile_pitch_m);
  across0_ = -0.5 * p_.tactile_cols * p_.tactile_pitch_m;
}

TactileFrame TactileModel::render(double time_s, const std::vector<PadContact>& contacts,
                                  SensorNoise& noise) const {
  TactileFrame frame;
  frame.time_s = time_s;
  frame.rows = p_.tactile_rows;
  frame.cols = p_.tactile_cols;
  // As the sensor reports it: TACTILE and /hand/tactile carry the pitch as a float32, so the
  // frame carries that value too and an in-process reader sees what the wire delivers.
  frame.cell_pitch_m = static_cast<float>(p_.tactile_pitch_m);
  const int n = frame.rows * frame.cols;
  std::array<std::vector<double>, kNumFingers> acc;
  for (auto& a : acc) a.assign(n, 0.0);

  const double cell_area = p_.tactile_pitch_m * p_.tactile_pitch_m;
  const double sigma = std::max(1e-4, p_.tactile_spread_radius_m * 0.5);
  const int reach =
      static_cast<int>(std::ceil(2.0 * p_.tactile_spread_radius_m / p_.tactile_pitch_m)) + 1;
  for (const PadContact& c : contacts) {
    if (c.finger < 0 || c.finger >= kNumFingers || c.normal_force_n <= 0.0) continue;
    // The elastomer spreads a point load as a Gaussian footprint; each cell receives the share
    // of the load over its centre (normalised over the cells so the total force is kept).
    const int row_c = static_cast<int>(std::floor((c.along_m - along0_) / p_.tactile_pitch_m));
    const int col_c = static_cast<int>(std::floor((c.across_m - across0_) / p_.tactile_pitch_m));
    double weight_sum = 0.0;
    std::vector<std::pair<int, double>> cells;
    for (int r = row_c - reach; r <= row_c + reach; ++r) {
      if (r < 0 || r >= frame.rows) continue;
      for (int col = col_c - reach; col <= col_c + reach; ++col) {
        if (col < 0 || col >= frame.cols) continue;
        const double dx = cellAlongM(r) - c.along_m;
        const double dy = cellAcrossM(col) - c.across_m;
        const double w = std::exp(-(dx * dx + dy * dy) / (2.0 * sigma * sigma));
        if (w < 1e-4) continue;
        cells.emplace_back(r * frame.cols + col, w);
        weight_sum += w;
      }
    }
    if (weight_sum <= 0.0) continue;  // the load fell outside the sensing area
    // Normalise by the footprint's full weight so a contact at the grid edge loses its share
    // that falls outside the sensing area.
    const double full = 2.0 * M_PI * sigma * sigma / cell_area;
    const double norm = std::max(weight_sum, full);
    for (const auto& [idx, w] : cells)
      acc[c.finger][idx] += c.normal_force_n * (w / norm) / cell_area;
  }
  const double resolution = p_.tactile_max_kpa / 4095.0;
  for (int f = 0; f < kNumFingers; ++f) {
    frame.pressure_kpa[f].resize(n);
    for (int i = 0; i < n; ++i) {
      double kpa = acc[f][i] * 1e-3;
      if (p_.noise) {
        if (kpa > 0.0) kpa += noise.gaussian(p_.tactile_noise_kpa);
        if (kpa < p_.tactile_threshold_kpa) kpa = 0.0;
        kpa = quantize(std::min(kpa, p_.tactile_max_kpa), resolution);
      } else {
        kpa = std::min(kpa, p_.tactile_max_kpa);
      }
      frame.pressure_kpa[f][i] = static_cast<float>(kpa);
    }
  }
  return frame;
}

}  // namespace sim
}  // namespace robust_grasp_primitive
