# Record-log test data (tests/rt/data/record_logs/README.md): a short run of paper §5.2.3 at a
# 5 ms loop period. A palm comes in beside the path ahead of the robot (arm deflection,
# re-plan). Requirements exercised: SR-05, SR-03, SR-11.
name: short_palm_deflect
description: >
  Record-log test data: a right palm comes in beside the path and stays (SR-05, SR-11).
duration_s: 4.0
seed: 1002
kinect: skeleton
robot:
  start_m: [0.30, -0.45, 0.40]
  target_m: [0.30, 0.60, 0.40]
  speed_mps: 0.30
people:
  - name: operator
    id: 1
    facing_deg: 180
    torso:
      - {t_s: 0.0, at_m: [1.30, 0.20, 0.35]}
    head:
      - {t_s: 0.0, at_m: [1.30, 0.20, 0.82]}
    hand_right:
      - {t_s: 0.0, at_m: [1.10, 0.05, 0.05]}
      - {t_s: 0.6, at_m: [0.46, 0.12, 0.40]}
      - {t_s: 4.0, at_m: [0.46, 0.12, 0.40]}
    elbow_right:
      - {t_s: 0.0, at_m: [1.20, 0.02, 0.33]}
      - {t_s: 0.6, at_m: [0.86, 0.08, 0.50]}
      - {t_s: 4.0, at_m: [0.86, 0.08, 0.50]}
controller_config:
  loop: {period_ms: 5}
expect:
  collisions: 0
  modes_seen: [arm_deflect]
  reaction: off            # timing is not the point of these runs (5 ms loop)
  e2e_latency_p99: off
