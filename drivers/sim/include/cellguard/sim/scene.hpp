#pragma once
// A synthetic robot cell at one instant, for rendering camera images (drivers/sim) and depth
// images (drivers/kinect). World frame = robot base frame, metres, z up (SPEC §2).
// Plain, trivially copyable, fixed capacity: a scene can be built per frame without heap,
// copied through a ring or a shared-memory slot, and compared bit for bit.
#include <array>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "cellguard/core/vec.hpp"

namespace cellguard::sim {

inline constexpr std::size_t kMaxSceneSpheres = 32;
inline constexpr std::size_t kMaxSceneCapsules = 64;
inline constexpr std::size_t kMaxSceneBoxes = 32;
inline constexpr std::size_t kMaxSceneCylinders = 16;

/// Surface colour as the overhead camera sees it at light_gain 1 (B, G, R; 0..255).
/// Grey cameras use the luma 0.299 R + 0.587 G + 0.114 B (OpenCV's BGR2GRAY weights).
struct Colour {
  std::uint8_t b{128};
  std::uint8_t g{128};
  std::uint8_t r{128};
};
constexpr Colour grey(std::uint8_t level) noexcept { return {level, level, level}; }

/// Ball: a head, a hand, a tool tip.
struct Sphere {
  core::Vec3 center_m{};
  double radius_m{0.0};
  Colour colour{};
};

/// Segment a-b swept by a ball: forearm, upper arm, torso, a robot link.
struct Capsule {
  core::Vec3 a_m{};
  core::Vec3 b_m{};
  double radius_m{0.0};
  Colour colour{};
};

/// Box aligned with the world axes: a crate, a table, a fixture.
struct Box {
  core::Vec3 min_m{};
  core::Vec3 max_m{};
  Colour colour{};
};

/// Cylinder with a vertical axis: an umbrella, a bin, a post. base_m is the centre of its
/// bottom disc; it reaches up to base_m.z + height_m.
struct Cylinder {
  core::Vec3 base_m{};
  double radius_m{0.0};
  double height_m{0.0};
  Colour colour{};
};

/// The scene: primitives (first `*_count` entries valid), the floor and the lighting.
/// Rendering: the floor is the plane z = floor_z_m with floor_colour; every colour (floor
/// included) is multiplied by light_gain and saturated, so a light switched off or on is a
/// change of light_gain (the paper's lighting levels). Primitives occlude each other by
/// distance from the camera (painter's order per primitive).
struct Scene {
  std::int64_t stamp_ns{0};  ///< the instant the scene shows (CLOCK_MONOTONIC ns)
  double floor_z_m{0.0};
  Colour floor_colour{grey(90)};
  double light_gain{1.0};    ///< global gain on all brightness, > 0

  std::array<Sphere, kMaxSceneSpheres> spheres{};
  std::array<Capsule, kMaxSceneCapsules> capsules{};
  std::array<Box, kMaxSceneBoxes> boxes{};
  std::array<Cylinder, kMaxSceneCylinders> cylinders{};
  std::uint32_t sphere_count{0};
  std::uint32_t capsule_count{0};
  std::uint32_t box_count{0};
  std::uint32_t cylinder_count{0};

  /// Append helpers: false (and nothing added) when that capacity is full.
  bool add(const Sphere& s) noexcept { return push(spheres, sphere_count, s); }
  bool add(const Capsule& c) noexcept { return push(capsules, capsule_count, c); }
  bool add(const Box& b) noexcept { return push(boxes, box_count, b); }
  bool add(const Cylinder& c) noexcept { return push(cylinders, cylinder_count, c); }
  /// Removes every primitive; floor and lighting stay.
  void clear_primitives() noexcept { sphere_count = capsule_count = box_count = cylinder_count = 0; }

 private:
  template <class T, std::size_t N>
  static bool push(std::array<T, N>& arr, std::uint32_t& count, const T& v) noexcept {
    if (count >= N) {
      return false;
    }
    arr[count++] = v;
    return true;
  }
};
static_assert(std::is_trivially_copyable_v<Scene>);

}  // namespace cellguard::sim
