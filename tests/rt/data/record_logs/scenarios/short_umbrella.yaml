# Record-log test data (tests/rt/data/record_logs/README.md): a short run of paper §5.2.1 at a
# 5 ms loop period. An umbrella appears ahead of the robot and is pushed at it (non-human
# avoidance, escape). Requirements exercised: SR-06, SR-11.
name: short_umbrella
description: >
  Record-log test data: an umbrella appears in the path and is pushed at the robot (SR-06, SR-11).
duration_s: 2.5
seed: 1003
kinect: skeleton
robot:
  start_m: [0.30, 0.30, 0.40]
  target_m: [0.30, -1.00, 0.40]
  speed_mps: 0.25
obstacles:
  - name: umbrella
    shape: cylinder
    radius_m: 0.06
    height_m: 0.6
    grey: 235
    present: {from_s: 0.3}
    path:
      - {t_s: 0.0, at_m: [0.30, -0.20, 0.0]}
      - {t_s: 0.8, at_m: [0.30, -0.20, 0.0]}
      - {t_s: 2.5, at_m: [0.30, 0.05, 0.0]}
controller_config:
  loop: {period_ms: 5}
expect:
  collisions: 0
  modes_seen: [avoid_obstacle]
  reaction: off            # timing is not the point of these runs (5 ms loop)
  e2e_latency_p99: off
