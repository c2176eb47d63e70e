#include "cellguard/core/kalman.hpp"

namespace cellguard::core {

ProcessNoise process_noise(const TrackerParams& p, double dt_s) noexcept {
  if (p.noise_model == ProcessNoiseModel::kConstant) {
    return {p.q_pos_m2, 0.0, p.q_vel_m2ps2};
  }
  const double s2 = p.sigma_accel_mps2 * p.sigma_accel_mps2;
  const double dt2 = dt_s * dt_s;
  return {s2 * dt2 * dt2 / 4.0, s2 * dt2 * dt_s / 2.0, s2 * dt2};
}

AxisState axis_init(double x0, const TrackerParams& p) noexcept {
  const double s2 = p.sigma0_m * p.sigma0_m;
  const double t = p.init_interval_s;
  return {x0, 0.0, s2, s2 / t, s2 / (t * t)};
}

AxisState axis_predict(const AxisState& s, double dt_s, const TrackerParams& p) noexcept {
  const ProcessNoise q = process_noise(p, dt_s);
  AxisState o;
  o.x = s.x + dt_s * s.v;
  o.v = s.v;
  // H P H^T with H = [[1, t], [0, 1]]
  o.p00 = s.p00 + 2.0 * dt_s * s.p01 + dt_s * dt_s * s.p11 + q.q00;
  o.p01 = s.p01 + dt_s * s.p11 + q.q01;
  o.p11 = s.p11 + q.q11;
  return o;
}

AxisState axis_update(const AxisState& pred, double z, double r_m2) noexcept {
  const double s = pred.p00 + r_m2;  // F P F^T + R
  const double k0 = pred.p00 / s;
  const double k1 = pred.p01 / s;
  const double nu = z - pred.x;
  AxisState o;
  o.x = pred.x + k0 * nu;
  o.v = pred.v + k1 * nu;
  // (I - K F) P: [[(1-k0) p00, (1-k0) p01], [p01 - k1 p00, p11 - k1 p01]]; symmetric because
  // k1 p00 = p01 p00 / s = k0 p01.
  o.p00 = (1.0 - k0) * pred.p00;
  o.p01 = (1.0 - k0) * pred.p01;
  o.p11 = pred.p11 - k1 * pred.p01;
  return o;
}

}  // namespace cellguard::core
