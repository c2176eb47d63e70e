#include "cellguard/kinect/extractor/background_model.hpp"

#include <algorithm>

namespace cellguard::kinect {

namespace {

// Axial noise of a Kinect v1 (Nguyen, Izadi & Lovell 2012), for the background margin.
constexpr double kNoiseA = 0.0012;
constexpr double kNoiseB = 0.0019;
constexpr double kNoiseZ0 = 0.4;

}  // namespace

void BackgroundModel::init(const BackgroundParams& p, std::uint32_t nodes) {
  p_ = p;
  sum_.assign(nodes, 0.0F);
  count_.assign(nodes, 0);
  z_.assign(nodes, 0.0F);
  reset();
}

void BackgroundModel::reset() noexcept {
  learned_ = 0;
  std::fill(sum_.begin(), sum_.end(), 0.0F);
  std::fill(count_.begin(), count_.end(), std::uint16_t{0});
  std::fill(z_.begin(), z_.end(), 0.0F);
}

bool BackgroundModel::learning() const noexcept {
  return p_.mode == BackgroundMode::kLearn && learned_ < p_.learn_frames;
}

bool BackgroundModel::apply(DepthGrid& grid) noexcept {
  if (p_.mode != BackgroundMode::kLearn) {
    return true;
  }
  const std::uint32_t n = grid.nodes();
  const float* pz = grid.zs();
  if (learned_ < p_.learn_frames) {
    for (std::uint32_t i = 0; i < n; ++i) {
      if (grid.foreground(i) && count_[i] < 0xFFFF) {
        sum_[i] += pz[i];
        ++count_[i];
      }
    }
    ++learned_;
    if (learned_ == p_.learn_frames) {
      const double need = p_.min_valid_fraction * static_cast<double>(p_.learn_frames);
      for (std::uint32_t i = 0; i < n; ++i) {
        const bool known = count_[i] > 0 && static_cast<double>(count_[i]) >= need;
        z_[i] = known ? sum_[i] / static_cast<float>(count_[i]) : 0.0F;
      }
    }
    return false;
  }
  for (std::uint32_t i = 0; i < n; ++i) {
    const float b = z_[i];
    if (!grid.foreground(i) || b <= 0.0F) {
      continue;  // no background known here: anything seen is a candidate
    }
    const double dz = static_cast<double>(b) - kNoiseZ0;
    const double sigma = kNoiseA + kNoiseB * dz * dz;
    const double margin = std::max(p_.margin_m, p_.margin_sigmas * sigma);
    if (static_cast<double>(pz[i]) >= static_cast<double>(b) - margin) {
      grid.clear_foreground(i);
    }
  }
  return true;
}

}  // namespace cellguard::kinect
