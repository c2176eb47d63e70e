# Issue 15, defect 4: a person leans over the table with the head at about rho from the robot
# and walks alongside it at the robot's own speed: the true closing speed is zero the whole
# time (the truth's danger index is 0), the head is in the overhead camera's view and within
# rho, but outside the robot's movement area. The depth-mode skeleton's head velocity is noisy;
# the head trigger must not fire on that noise (DI - k sigma_DI > F, SR-04): no retreat, no hold,
# the target reached. (SSM still caps the speed and may stop the robot briefly, against the
# robot's link from its base: shown as hold with reason ssm_stop.) Before issue 15 the noise alone (DI 0.34 in depth mode) made the robot
# retreat and hold.
# Issue 9 (S_p braking along the path): under the constant human speed SSM slows the robot near
# the head early on, so it lags the walker. The walker used to stop at the robot's target at
# 7.33 s; the lagging robot then closed on the standing head (a true DI of ~0.11 m/s, above the
# hold threshold): a real approach, and the head hold (SR-04) stayed latched. The walker now keeps
# walking at the same 0.15 m/s past the target, as the premise says (true closing speed never
# above zero), and the run is 13 s long.
name: head_alongside_at_rho
requirements: [SR-04, SR-03]
description: >
  Robot runs +y along x = -0.25 at 0.15 m/s; a person's head (x = 0.45, 0.70 m from the path,
  z = 0.55) moves +y beside it at the same speed and on past the target. Depth mode. Expect no head retreat, the
  target reached, no collision.
duration_s: 13
seed: 1504
kinect: depth
robot:
  start_m: [-0.25, -0.90, 0.40]
  target_m: [-0.25, 0.20, 0.40]
  speed_mps: 0.15
people:
  - name: walker
    id: 1
    facing_deg: 180
    torso:
      - {t_s: 0.0, at_m: [0.95, -0.90, 0.30]}
      - {t_s: 12.0, at_m: [0.95, 0.90, 0.30]}
    head:
      - {t_s: 0.0, at_m: [0.45, -0.90, 0.55]}
      - {t_s: 12.0, at_m: [0.45, 0.90, 0.55]}
expect:
  collisions: 0
  min_separation_m: 0.05
  reached_target: true
  modes_not_seen: [head_retreat]
  reaction: off
  e2e_latency_p99: {max_ms: 5.0, allowance_ms: 15.0}
allowance_note: >
  e2e latency: 15 ms allowance for the shared VM's scheduling stalls (README "Timing
  allowances"); raw figure reported.
