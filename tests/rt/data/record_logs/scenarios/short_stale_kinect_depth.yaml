# Record-log test data (tests/rt/data/record_logs/README.md): the real depth path (Kinect
# driver and skeleton extractor in the controller) at a 5 ms loop period, with the depth
# stream dropped and then frozen (protective stops, recovery). Requirements exercised: SR-01,
# SR-11.
name: short_stale_kinect_depth
description: >
  Record-log test data: depth path, a bystander; Kinect depth drops (0.3 s), then freezes
  (0.3 s) (SR-01, SR-11).
duration_s: 2.5
seed: 1004
kinect: depth
robot:
  start_m: [0.30, -0.50, 0.40]
  target_m: [0.30, 0.50, 0.40]
  speed_mps: 0.25
  repeat: true
people:
  - name: bystander
    id: 3
    torso:
      - {t_s: 0.0, at_m: [1.45, 0.40, 0.35]}
faults:
  - {t_s: 0.4, kind: drop, stream: kinect, duration_s: 0.3}
  - {t_s: 1.4, kind: freeze, stream: kinect, duration_s: 0.3}
controller_config:
  loop: {period_ms: 5}
expect:
  collisions: 0
  hazard: none
  modes_seen: [protective_stop, normal]
  reaction: off            # timing is not the point of these runs (5 ms loop)
  e2e_latency_p99: off
