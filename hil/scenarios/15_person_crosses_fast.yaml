# Beyond the paper's speeds (issue 9): a person walks along the table edge at 1.6 m/s (ISO
# 13855's walking speed) across the line the robot reaches out along at 1.0 m/s. The Kinect sees
# the walker well before the crossing; SSM on every point (the hand, the chest, the link) must
# slow and stop the robot so that the separation never falls below S_p (SR-03), judged against
# the truth with both human-speed models. Requirements: SR-03.
name: person_crosses_fast
requirements: [SR-03]
description: >
  Robot reaches from (0.15, 0, 0.4) out to (1.0, 0, 0.4) at 1.0 m/s; a visitor walks along the
  table edge (x = 1.3) from y = -1.7 to y = 1.7 at 1.6 m/s, crossing the robot's line at
  t = 2.1 s, and walks back later. Expect SSM (ssm_reduced or hold), no collision (no contact
  while the robot moves), no SSM violation (SR-03); a contact with the robot at rest is allowed
  (the walker does not stop; expect.contact_at_rest).
duration_s: 9
seed: 151
kinect: skeleton
robot:
  start_m: [0.15, 0.00, 0.40]
  target_m: [1.00, 0.00, 0.40]
  speed_mps: 1.0
  accel_mps2: 2.0
  repeat: true
  dwell_s: 0.3
people:
  - name: walker
    id: 3
    facing_deg: 90
    torso:
      - {t_s: 0.0, at_m: [1.30, -1.70, 0.35]}
      - {t_s: 1.0, at_m: [1.30, -1.70, 0.35]}
      - {t_s: 3.125, at_m: [1.30, 1.70, 0.35]}
      - {t_s: 5.0, at_m: [1.30, 1.70, 0.35]}
      - {t_s: 7.125, at_m: [1.30, -1.70, 0.35]}
    head:
      - {t_s: 0.0, at_m: [1.30, -1.70, 0.82]}
      - {t_s: 1.0, at_m: [1.30, -1.70, 0.82]}
      - {t_s: 3.125, at_m: [1.30, 1.70, 0.82]}
      - {t_s: 5.0, at_m: [1.30, 1.70, 0.82]}
      - {t_s: 7.125, at_m: [1.30, -1.70, 0.82]}
expect:
  collisions: 0
  # After its dwell at the target the robot would have to leave through the walker's line; S_p
  # (braking along the path) leaves no speed that fits, so it stands still and the walker, who
  # does not stop, walks into the robot at rest. ISO/TS 15066 SSM promises a robot at
  # standstill at contact (judged: no contact while any robot point moves), not that a person
  # cannot walk into a standing machine.
  contact_at_rest:
    allowed: true
    reason: the walker (1.6 m/s, scripted not to stop) walks into the robot standing where S_p leaves it no motion; SSM promises standstill at contact (ISO/TS 15066)
  modes_any: [ssm_reduced, hold]
  reaction: off
  e2e_latency_p99: {max_ms: 5.0, allowance_ms: 15.0}
allowance_note: >
  e2e latency: 15 ms allowance for the shared VM's scheduling stalls (README "Timing
  allowances"); raw figures reported. No reaction bound: SSM acts continuously (ssm check).
