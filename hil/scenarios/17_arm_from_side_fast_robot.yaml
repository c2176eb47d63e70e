# Beyond the paper's speeds (issue 9): the robot shuttles at 1.0 m/s while a person beside the
# table reaches an arm in from the side, towards the robot's path, at about 1 m/s. Every robot
# point (the TCP ball and the link from the base) against every point of the arm (SR-03).
# Requirements: SR-03, SR-05.
name: arm_from_side_fast_robot
requirements: [SR-03, SR-05]
description: >
  Robot shuttles along y (x = 0.35) between -0.65 and 0.65 at 1.0 m/s; a person at the -y side
  of the table reaches the left arm in along +y to (0.55, -0.25, 0.42), 0.2 m beside the path,
  and keeps it there 2.5 s (a hand put onto the path line itself would be hit by a standing
  robot: contact the robot cannot avoid).
  Expect a human strategy (SSM, hold, arm deflection), no collision, no SSM violation.
duration_s: 10
seed: 171
kinect: skeleton
robot:
  start_m: [0.35, 0.65, 0.40]
  target_m: [0.35, -0.65, 0.40]
  speed_mps: 1.0
  accel_mps2: 2.0
  repeat: true
  dwell_s: 0.2
people:
  - name: reacher
    id: 5
    facing_deg: 90
    torso:
      - {t_s: 0.0, at_m: [0.55, -1.25, 0.35]}
    head:
      - {t_s: 0.0, at_m: [0.55, -1.25, 0.82]}
    hand_left:
      - {t_s: 0.0, at_m: [0.75, -1.05, 0.05]}
      - {t_s: 2.0, at_m: [0.75, -1.05, 0.05]}
      - {t_s: 3.0, at_m: [0.55, -0.25, 0.42]}
      - {t_s: 5.5, at_m: [0.55, -0.25, 0.42]}
      - {t_s: 6.5, at_m: [0.75, -1.05, 0.05]}
    elbow_left:
      - {t_s: 0.0, at_m: [0.70, -1.15, 0.30]}
      - {t_s: 2.0, at_m: [0.70, -1.15, 0.30]}
      - {t_s: 3.0, at_m: [0.62, -0.70, 0.45]}
      - {t_s: 5.5, at_m: [0.62, -0.70, 0.45]}
      - {t_s: 6.5, at_m: [0.70, -1.15, 0.30]}
expect:
  collisions: 0
  modes_any: [ssm_reduced, hold, arm_deflect, replan]
  reaction: off
  e2e_latency_p99: {max_ms: 5.0, allowance_ms: 15.0}
allowance_note: >
  e2e latency: 15 ms allowance for the shared VM's scheduling stalls (README "Timing
  allowances"); raw figures reported.
