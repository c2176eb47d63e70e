#pragma once
// Kinect v1 raw 11-bit disparity code <-> metric depth, and pixel <-> 3-D point.
//
// Model (README "Depth model"): z_m = a_m / (b_raw - raw), the closed form of libfreenect's
// freenect_raw_to_mm() (src/registration.c) with the zero-plane constants of KINECT-FACTS.md:
// a = 4 * 10 * ref_distance * emitter_distance / ref_pixel_size, b = 4 * (emitter / pixel +
// const_shift + 0.375). Its inverse, raw = b - a / z, writes fakenect dumps from millimetres.
// The driver and `cellguard convert` use this one class, so a round trip mm -> raw -> m
// reproduces the input within one quantisation step (z^2 / a).
#include <array>
#include <cstdint>

#include "cellguard/core/status.hpp"
#include "cellguard/kinect/params.hpp"

namespace cellguard::kinect {

class DepthModel {
 public:
  /// Builds the raw -> metres table (2048 entries). Errors: parameters out of range (the
  /// fields of kinect.depth_model.*). Not real-time (once at start-up), no heap.
  [[nodiscard]] core::Status init(const DepthModelParams& p) noexcept;

  /// Depth of a raw code in metres; 0 for "no depth" (2047, codes >= b, outside
  /// [min_depth_m, max_depth_m], codes >= 2048). Real-time safe (table lookup).
  [[nodiscard]] float raw_to_m(std::uint16_t raw) const noexcept {
    return raw < kRawCodes ? lut_m_[raw] : 0.0F;
  }
  /// Unclamped model value a / (b - raw) in metres (0 when raw >= b). For tests and tools.
  [[nodiscard]] double model_m(double raw) const noexcept;

  /// Nearest raw code for a depth in metres; kRawNoDepth for z <= 0, non-finite z, or a depth
  /// the 11-bit code cannot express (nearer than a / b, farther than code 2046). Real-time safe.
  [[nodiscard]] std::uint16_t m_to_raw(double z_m) const noexcept;
  /// Same for millimetres with 0 = no depth (the skeltrack-depth / FREENECT_DEPTH_MM format).
  [[nodiscard]] std::uint16_t mm_to_raw(std::uint16_t mm) const noexcept {
    return mm == 0 ? kRawNoDepth : m_to_raw(static_cast<double>(mm) * 1e-3);
  }
  /// Depth step between adjacent raw codes at z (metres): z^2 / a.
  [[nodiscard]] double step_m(double z_m) const noexcept { return z_m * z_m / p_.a_m; }

  [[nodiscard]] const DepthModelParams& params() const noexcept { return p_; }
  [[nodiscard]] bool ready() const noexcept { return ready_; }

 private:
  DepthModelParams p_{};
  std::array<float, kRawCodes> lut_m_{};
  bool ready_{false};
};

/// Pinhole back-projection with the depth intrinsics (Kinect frame: x right, y down, z ahead).
struct PinholeDepth {
  double fx{594.21};
  double fy{591.04};
  double cx{339.5};
  double cy{242.7};

  static PinholeDepth from(const IntrinsicsParams& p) noexcept { return {p.fx_px, p.fy_px, p.cx_px, p.cy_px}; }
  /// 3-D point (Kinect frame, metres) of pixel (u, v) at depth z. Real-time safe.
  void back_project(double u, double v, double z, double& x, double& y) const noexcept {
    x = (u - cx) * z / fx;
    y = (v - cy) * z / fy;
  }
  /// Pixel of a Kinect-frame point; false when z <= 0. Real-time safe.
  bool project(double x, double y, double z, double& u, double& v) const noexcept {
    if (!(z > 0.0)) {
      return false;
    }
    u = fx * x / z + cx;
    v = fy * y / z + cy;
    return true;
  }
};

/// The Kinect's depth camera as a cell's KinectParams describe it: the raw <-> metres model,
/// the pinhole intrinsics and the pose. The one set-up of every user (extractor, renderer).
struct DepthCamera {
  DepthModel model{};
  PinholeDepth pinhole{};
  std::array<double, 16> world_from_kinect{};  ///< row-major, p_world = T p_kinect

  /// validate(p) (every kinect.* key), then the model's table. Not real-time, no heap.
  [[nodiscard]] core::Status init(const KinectParams& p) noexcept;
};

}  // namespace cellguard::kinect
