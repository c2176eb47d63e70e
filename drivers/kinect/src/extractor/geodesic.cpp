#include "cellguard/kinect/extractor/geodesic.hpp"

#include <cmath>
#include <limits>

namespace cellguard::kinect {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

}  // namespace

void Geodesic::init(std::uint32_t nodes) {
  heap_.assign(nodes, HeapItem{0.0F, 0});
  heap_pos_.assign(nodes, -1);
  heap_size_ = 0;
  bridge_end_.assign(nodes, 0);
  marked_count_ = 0;
  bridges_ = nullptr;
  bridge_count_ = 0;
  dist_local_.assign(nodes, kInf);
  touched_.assign(nodes, 0);
  touched_count_ = 0;
}

void Geodesic::set_bridges(const Segmentation& seg) noexcept {
  for (std::uint32_t k = 0; k < marked_count_; ++k) {
    bridge_end_[static_cast<std::size_t>(marked_[k])] = 0;
  }
  marked_count_ = 0;
  bridges_ = seg.bridges();
  bridge_count_ = seg.bridge_count();
  for (std::uint32_t b = 0; b < bridge_count_; ++b) {
    for (const std::int32_t end : {bridges_[b].a, bridges_[b].b}) {
      bridge_end_[static_cast<std::size_t>(end)] = 1;
      marked_[marked_count_++] = end;
    }
  }
}

void Geodesic::push(float d, std::int32_t node) noexcept {
  // Indexed binary heap: a node is in it at most once; a shorter distance moves it up.
  auto i = heap_pos_[static_cast<std::size_t>(node)];
  if (i < 0) {
    if (heap_size_ >= heap_.size()) {
      return;  // cannot happen: capacity = all nodes
    }
    i = static_cast<std::int32_t>(heap_size_++);
  } else if (d >= heap_[static_cast<std::size_t>(i)].d) {
    return;
  }
  while (i > 0) {
    const std::int32_t parent = (i - 1) / 2;
    const HeapItem& pi = heap_[static_cast<std::size_t>(parent)];
    if (pi.d <= d) {
      break;
    }
    heap_[static_cast<std::size_t>(i)] = pi;
    heap_pos_[static_cast<std::size_t>(pi.node)] = i;
    i = parent;
  }
  heap_[static_cast<std::size_t>(i)] = HeapItem{d, node};
  heap_pos_[static_cast<std::size_t>(node)] = i;
}

Geodesic::HeapItem Geodesic::pop() noexcept {
  const HeapItem top = heap_[0];
  heap_pos_[static_cast<std::size_t>(top.node)] = -1;
  --heap_size_;
  if (heap_size_ > 0) {
    const HeapItem last = heap_[heap_size_];
    std::size_t i = 0;
    for (;;) {
      std::size_t c = 2 * i + 1;
      if (c >= heap_size_) {
        break;
      }
      if (c + 1 < heap_size_ && heap_[c + 1].d < heap_[c].d) {
        ++c;
      }
      if (heap_[c].d >= last.d) {
        break;
      }
      heap_[i] = heap_[c];
      heap_pos_[static_cast<std::size_t>(heap_[i].node)] = static_cast<std::int32_t>(i);
      i = c;
    }
    heap_[i] = last;
    heap_pos_[static_cast<std::size_t>(last.node)] = static_cast<std::int32_t>(i);
  }
  return top;
}

void Geodesic::clear() noexcept {
  for (std::size_t i = 0; i < heap_size_; ++i) {
    heap_pos_[static_cast<std::size_t>(heap_[i].node)] = -1;
  }
  heap_size_ = 0;
}

void Geodesic::relax(float* dist, std::int32_t* pred, bool track, std::int32_t from, std::int32_t to,
                     float d) noexcept {
  const auto tu = static_cast<std::size_t>(to);
  if (d < dist[tu]) {
    if (track && !std::isfinite(dist[tu])) {
      touched_[touched_count_++] = to;
    }
    dist[tu] = d;
    if (pred != nullptr) {
      pred[tu] = from;
    }
    push(d, to);
  }
}

void Geodesic::run(const DepthGrid& grid, float* dist, std::int32_t* pred, float limit_m, bool track) noexcept {
  // Linked grid neighbours (same piece, hence same person) with their precomputed lengths,
  // plus the bridges between pieces.
  const auto w = static_cast<std::int32_t>(grid.width());
  const std::int32_t offs[8] = {-w - 1, -w, -w + 1, -1, 1, w - 1, w, w + 1};
  while (heap_size_ > 0) {
    const HeapItem top = pop();
    if (top.d > limit_m) {
      break;
    }
    const auto iu = static_cast<std::size_t>(top.node);
    const std::uint8_t m = grid.links(iu);
    const float* wt = grid.link_lengths(iu);
    for (int k = 0; k < 8; ++k) {
      if ((m & (1U << k)) != 0) {
        relax(dist, pred, track, top.node, top.node + offs[k], top.d + wt[k]);
      }
    }
    if (bridge_end_[iu] != 0) {
      for (std::uint32_t b = 0; b < bridge_count_; ++b) {
        const Bridge& br = bridges_[b];
        const std::int32_t j = br.a == top.node ? br.b : (br.b == top.node ? br.a : -1);
        if (j >= 0) {
          relax(dist, pred, track, top.node, j, top.d + br.length_m);
        }
      }
    }
  }
  clear();
}

std::uint32_t Geodesic::gather_local(const DepthGrid& grid, std::int32_t source, float radius_m) noexcept {
  reset_local();
  clear();
  dist_local_[static_cast<std::size_t>(source)] = 0.0F;
  touched_[touched_count_++] = source;
  push(0.0F, source);
  run(grid, dist_local_.data(), nullptr, radius_m, true);
  return touched_count_;
}

void Geodesic::reset_local() noexcept {
  for (std::uint32_t t = 0; t < touched_count_; ++t) {
    dist_local_[static_cast<std::size_t>(touched_[t])] = kInf;
  }
  touched_count_ = 0;
}

}  // namespace cellguard::kinect
