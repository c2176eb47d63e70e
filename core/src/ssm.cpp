#include "cellguard/core/ssm.hpp"

#include <algorithm>
#include <cmath>

namespace cellguard::core {

double ssm_deceleration(const SsmParams& p, const LimitParams& l, double published_mps2) noexcept {
  double a = p.a_stop_mps2;
  if (p.t_s_s > 0.0) {
    a = std::min(a, l.max_tcp_speed_mps / p.t_s_s);
  }
  if (published_mps2 > 0.0 && std::isfinite(published_mps2)) {
    a = std::min(a, published_mps2);
  }
  return a;
}

double ssm_protective_distance(double v_h_mps, double v_closing_mps, double v_speed_mps, const SsmTerms& t) noexcept {
  const double vh = std::max(v_h_mps, 0.0);
  const double v = std::max(v_speed_mps, std::abs(v_closing_mps));
  const double vc = v_closing_mps;
  const double t_s = v / t.a_mps2;  // braking along the path: the whole speed decays at a
  // The human's travel during T_r + T_s, the robot point's travel towards it during T_r and
  // while braking (its closing component decays with its speed: mean vc / 2 over T_s).
  const double moving = vh * t_s + vc * (t.t_r_s + 0.5 * t_s);
  return vh * t.t_r_s + t.fixed_m + std::max(moving, 0.0);
}

double ssm_protective_distance(double v_h_mps, double v_r_mps, const SsmTerms& t) noexcept {
  const double vr = std::max(v_r_mps, 0.0);
  return ssm_protective_distance(v_h_mps, vr, vr, t);
}

SsmMotionLimit ssm_motion_limit(double separation_m, double v_h_mps, double v_speed_bound_mps, const SsmTerms& t) noexcept {
  const double vh = std::max(v_h_mps, 0.0);
  const double v = std::max(v_speed_bound_mps, 0.0);
  // S_p(v_c, v) <= S with S_p(0, 0) = v_h T_r + fixed the standstill figure:
  //   v_h v / a + v_c (T_r + v / (2a)) <= S - S_p(0, 0).
  const double slack = separation_m - (vh * t.t_r_s + t.fixed_m);
  if (!(slack > 0.0) || !std::isfinite(v)) {
    return {0.0, 0.0};
  }
  const double t_s = v / t.a_mps2;
  const double closing = (slack - vh * t_s) / (t.t_r_s + 0.5 * t_s);
  if (closing >= 0.0) {
    return {std::isfinite(closing) ? closing : 0.0, v};
  }
  // Even v_c = 0 does not fit at the bound: the speed at which it does, v_h v / a = slack.
  return {0.0, t.a_mps2 * slack / vh};
}

double ssm_speed_cap(double separation_m, double v_h_mps, const SsmTerms& t) noexcept {
  const double vh = std::max(v_h_mps, 0.0);
  const double k0 = vh * t.t_r_s + t.fixed_m;  // S_p(0)
  const double slack = separation_m - k0;
  if (!(slack > 0.0)) {
    return 0.0;
  }
  // v^2 / (2a) + B v - slack = 0, B = T_r + v_h / a  =>  v = a (-B + sqrt(B^2 + 2 slack / a))
  const double a = t.a_mps2;
  const double b = t.t_r_s + vh / a;
  const double v = a * (-b + std::sqrt(b * b + 2.0 * slack / a));
  return std::isfinite(v) ? std::max(v, 0.0) : 0.0;
}

double ssm_constant_human_speed(const SsmParams& p, double separation_m, double margin_m) noexcept {
  return separation_m < p.v_h_near_distance_m + std::max(margin_m, 0.0) ? p.v_h_near_mps : p.v_h_constant_mps;
}

SegmentClosest closest_segments(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& q0,
                                const Eigen::Vector3d& q1) noexcept {
  // Minimise |p0 + s d1 - q0 - t d2|^2 over the unit square: the unconstrained minimum for s
  // with t eliminated, clamped, then t from s, clamped, and s again from the clamped t.
  constexpr double kEps = 1e-18;
  const Eigen::Vector3d d1 = p1 - p0;
  const Eigen::Vector3d d2 = q1 - q0;
  const Eigen::Vector3d r = p0 - q0;
  const double a = d1.squaredNorm();
  const double e = d2.squaredNorm();
  const double f = d2.dot(r);
  double s = 0.0;
  double t = 0.0;
  if (a > kEps || e > kEps) {
    if (a <= kEps) {
      t = std::clamp(f / e, 0.0, 1.0);
    } else {
      const double c = d1.dot(r);
      if (e <= kEps) {
        s = std::clamp(-c / a, 0.0, 1.0);
      } else {
        const double b = d1.dot(d2);
        const double denom = a * e - b * b;  // >= 0; 0 when parallel
        s = denom > kEps * a * e ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
        t = (b * s + f) / e;
        if (t < 0.0) {
          t = 0.0;
          s = std::clamp(-c / a, 0.0, 1.0);
        } else if (t > 1.0) {
          t = 1.0;
          s = std::clamp((b - c) / a, 0.0, 1.0);
        }
      }
    }
  }
  SegmentClosest out;
  out.s = s;
  out.t = t;
  out.p = p0 + s * d1;
  out.q = q0 + t * d2;
  out.distance_m = (out.p - out.q).norm();
  return out;
}

}  // namespace cellguard::core
