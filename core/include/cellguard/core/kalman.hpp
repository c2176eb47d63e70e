#pragma once
// Per-axis constant-velocity Kalman filter (paper eq. 5-17, SPEC §5). State (x, v), transition
// H = [[1, t], [0, 1]], position measured (F = [1 0]). Closed-form 2x2 arithmetic: no heap, no
// Eigen temporaries, bounded time. All functions are real-time safe.
#include "cellguard/core/params.hpp"

namespace cellguard::core {

/// Mean and covariance of one axis. P is symmetric: p01 == p10.
struct AxisState {
  double x{0.0};
  double v{0.0};
  double p00{0.0};
  double p01{0.0};
  double p11{0.0};
};

/// Process noise Q for an interval dt (seconds) under the configured model.
///  constant:            Q = diag(q_pos, q_vel) (the paper's Q0, eq. 12), independent of dt;
///  white acceleration:  Q = sigma_a^2 [[dt^4/4, dt^3/2], [dt^3/2, dt^2]].
struct ProcessNoise {
  double q00{0.0};
  double q01{0.0};
  double q11{0.0};
};
[[nodiscard]] ProcessNoise process_noise(const TrackerParams& p, double dt_s) noexcept;

/// Initial state (eq. 10-11): S(0) = (x0, 0), P(0) = [[s^2, s^2/t], [s^2/t, s^2/t^2]],
/// s = sigma0_m, t = init_interval_s.
[[nodiscard]] AxisState axis_init(double x0, const TrackerParams& p) noexcept;

/// Prediction (eq. 13-14): S = H S, P = H P H^T + Q.
[[nodiscard]] AxisState axis_predict(const AxisState& s, double dt_s, const TrackerParams& p) noexcept;

/// Innovation of a measurement z against a predicted state: nu = z - x, S = p00 + r.
struct Innovation {
  double nu{0.0};
  double s{0.0};
};
[[nodiscard]] inline Innovation axis_innovation(const AxisState& pred, double z, double r_m2) noexcept {
  return {z - pred.x, pred.p00 + r_m2};
}

/// Update (eq. 15-17): K = P F^T (F P F^T + R)^-1, S += K nu, P = (I - K F) P.
/// The covariance update is written in the symmetric form the paper's eq. 17 reduces to.
[[nodiscard]] AxisState axis_update(const AxisState& pred, double z, double r_m2) noexcept;

}  // namespace cellguard::core
