# Record-log test data (tests/rt/data/record_logs/README.md): a short run of paper §5.2.2 at a
# 5 ms loop period, so the log stays small. A head leans in towards the path ahead of the
# robot (head retreat, hold), then leaves. Requirements exercised: SR-04, SR-03, SR-11.
name: short_head_retreat
description: >
  Record-log test data: head leans in at ~0.6 m/s towards the path, stays, leaves (SR-04, SR-11).
duration_s: 3.0
seed: 1001
kinect: skeleton
robot:
  start_m: [0.30, -0.40, 0.40]
  target_m: [0.30, 0.40, 0.40]
  speed_mps: 0.25
people:
  - name: operator
    id: 1
    facing_deg: 180
    torso:
      - {t_s: 0.0, at_m: [1.30, 0.10, 0.35]}
      - {t_s: 0.2, at_m: [1.30, 0.10, 0.35]}
      - {t_s: 1.0, at_m: [1.05, 0.10, 0.30]}
      - {t_s: 2.0, at_m: [1.05, 0.10, 0.30]}
      - {t_s: 2.6, at_m: [1.30, 0.10, 0.35]}
    head:
      - {t_s: 0.0, at_m: [1.25, 0.10, 0.80]}
      - {t_s: 0.2, at_m: [1.25, 0.10, 0.80]}
      - {t_s: 1.0, at_m: [0.58, 0.10, 0.52]}
      - {t_s: 2.0, at_m: [0.58, 0.10, 0.52]}
      - {t_s: 2.6, at_m: [1.25, 0.10, 0.80]}
controller_config:
  loop: {period_ms: 5}
  strategy: {head_v0_mps: 0.3}
expect:
  collisions: 0
  modes_seen: [head_retreat, hold]
  reaction: off            # timing is not the point of these runs (5 ms loop)
  e2e_latency_p99: off
