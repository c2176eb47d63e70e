# Unknown is human (SPEC §7, issue 9): a person standing at the table is hidden from the Kinect
# (someone passes in front of it) for 3 s while the overhead camera still sees their arm on
# the table. The lost person latches a hold at the joint timeout, and the robot stays held
# until the camera shows the zone clear (SPEC §5), then resumes after the hold-off.
# Requirements: SR-03, SR-04.
name: person_occluded_from_kinect
requirements: [SR-03, SR-04]
description: >
  An operator rests a hand on the table 0.25 m beside the robot's path; from t = 3 s to 6 s the
  Kinect cannot see them; at t = 6.5 s the hand is withdrawn. Expect hold (lost in the zone),
  no collision, no SSM violation, the target reached after the hand is gone.
duration_s: 12
seed: 181
kinect: skeleton
robot:
  start_m: [0.30, -0.65, 0.40]
  target_m: [0.30, 0.65, 0.40]
  speed_mps: 0.25
  repeat: true
  dwell_s: 0.3
people:
  - name: operator
    id: 2
    facing_deg: 180
    torso:
      - {t_s: 0.0, at_m: [1.25, 0.10, 0.35]}
    head:
      - {t_s: 0.0, at_m: [1.25, 0.10, 0.82]}
    hand_right:
      - {t_s: 0.0, at_m: [1.10, 0.00, 0.05]}
      - {t_s: 1.0, at_m: [1.10, 0.00, 0.05]}
      - {t_s: 2.0, at_m: [0.60, 0.05, 0.05]}
      - {t_s: 6.5, at_m: [0.60, 0.05, 0.05]}
      - {t_s: 7.5, at_m: [1.10, 0.00, 0.05]}
    kinect_hidden: {from_s: 3.0, until_s: 6.0}
expect:
  collisions: 0
  modes_seen: [hold]
  reaction: off
  e2e_latency_p99: {max_ms: 5.0, allowance_ms: 15.0}
allowance_note: >
  e2e latency: 15 ms allowance for the shared VM's scheduling stalls (README "Timing
  allowances"); raw figures reported.
