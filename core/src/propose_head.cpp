// Head retreat (paper eq. 29-30 with v0 in m/s as SPEC §7 reads them, SR-04).
#include <cmath>

#include "decide.hpp"

namespace cellguard::core::detail {

Proposal propose_head(const TickView& tv, const SupervisorParams& p, StrategyMemory& mem) noexcept {
  const StrategyParams& sp = p.strategy;
  const DangerParams& dp = p.danger;
  Proposal out;
  out.mode = SafetyMode::kHeadRetreat;
  out.dominant = ObstacleClass::kHumanHead;
  // DI > F above its noise (DI - k sigma_DI > F, views.cpp) -> retreat, for at least the minimum
  // dwell once started; the strongest head leads.
  std::size_t head_k = kMaxPersons;
  const bool dwell = mem.retreating && tv.now_ns - mem.retreat_since_ns < sp.head_retreat_min_ns;
  for (std::size_t k = 0; k < kMaxPersons; ++k) {
    const PersonView& pv = tv.persons[k];
    if (!pv.active || !pv.danger || pv.cls != ObstacleClass::kHumanHead) {
      continue;
    }
    if ((pv.head_di_lo_mps > dp.f_head_mps || dwell) &&
        (head_k == kMaxPersons || pv.head_di_lo_mps > tv.persons[head_k].head_di_lo_mps)) {
      head_k = k;
    }
  }
  if (head_k == kMaxPersons) {
    mem.retreating = false;
    return out;
  }
  const PersonView& pv = tv.persons[head_k];
  const JointEstimate& head = pv.joints[static_cast<std::size_t>(JointId::kHead)];
  const Eigen::Vector3d hp = head.valid ? to_eigen(head.pos_m) : to_eigen(pv.joints[pv.nearest].pos_m);
  const UnitResult uh = unit(hp - tv.tcp);
  const double v_h = pv.head_approach_mps;  // the head's approach speed (of the estimate that triggered)
  if (!mem.retreating) {
    mem.retreat_since_ns = tv.now_ns;
  }
  mem.retreating = true;
  out.active = true;
  out.v = head_retreat(tv.v_plan, uh.ok ? uh.u : pv.u, head_retreat_scale(v_h, sp.head_v0_mps, sp.head_k_shape));
  out.reasons |= kReasonHeadDanger;
  return out;
}

}  // namespace cellguard::core::detail
