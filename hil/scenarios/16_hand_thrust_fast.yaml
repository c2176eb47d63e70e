# Issue 9: a hand thrust at 2.5 m/s, faster than ISO 13855's 2.0 m/s near speed, which the
# Kinect tracker's innovation gate rejects as an outlier for its first frames. What it tests: SSM
# holds the robot to a gated measurement that may be a motion as if the hand were there (Z_d +
# the distance to it, for a clean joint's first rejection the part beyond the gate; the measured
# model takes its speed as at least what the displacement took), and the joint restarts at the
# velocity its gated measurements show when they are a real motion (core/README "Gated
# measurements", "Restart moving"). Before (main b2e1644): constant
# 123 ms of SSM violation (deficit 0.047 m, min sep 0.207 m, target 8.21 s), measured 160 ms
# (0.085 m, 0.207 m, 8.03 s); after (issue 9 session 7): 0 ms in 3/3 runs per model, no
# collision, min sep 0.213 m / target 8.24 s (constant), 0.220 m / 8.10 s (measured).
# Beyond the paper's speeds (issue 9): a hand thrust at 2.5 m/s (faster than ISO 13855's 2.0
# m/s) from the table edge towards the robot's path while it passes at 0.25 m/s. SSM must have the
# robot slow enough, and stop it in time, that no robot point closes on the hand inside S_p.
# Requirements: SR-03.
name: hand_thrust_fast
requirements: [SR-03]
description: >
  Robot runs +y along x = 0.3 at 0.25 m/s; an operator at the table edge thrusts the right
  hand from beside the table to 0.2 m from the path in 0.28 s (2.5 m/s), holds it there 2 s,
  and withdraws it. Expect SSM (ssm_reduced or hold), no collision, no SSM violation; the
  target reached once the hand is gone.
duration_s: 10
seed: 161
kinect: skeleton
robot:
  start_m: [0.30, -0.70, 0.40]
  target_m: [0.30, 0.70, 0.40]
  speed_mps: 0.25
people:
  - name: operator
    id: 1
    facing_deg: 180
    torso:
      - {t_s: 0.0, at_m: [1.30, 0.10, 0.35]}
    head:
      - {t_s: 0.0, at_m: [1.30, 0.10, 0.82]}
    hand_right:
      - {t_s: 0.0, at_m: [1.15, -0.05, 0.10]}
      - {t_s: 2.0, at_m: [1.15, -0.05, 0.10]}
      - {t_s: 2.28, at_m: [0.50, 0.05, 0.40]}
      - {t_s: 4.3, at_m: [0.50, 0.05, 0.40]}
      - {t_s: 5.0, at_m: [1.15, -0.05, 0.10]}
    elbow_right:
      - {t_s: 0.0, at_m: [1.22, -0.05, 0.38]}
      - {t_s: 2.0, at_m: [1.22, -0.05, 0.38]}
      - {t_s: 2.28, at_m: [0.88, 0.02, 0.50]}
      - {t_s: 4.3, at_m: [0.88, 0.02, 0.50]}
      - {t_s: 5.0, at_m: [1.22, -0.05, 0.38]}
expect:
  collisions: 0
  reached_target: true
  modes_any: [ssm_reduced, hold, arm_deflect]
  reaction: off
  e2e_latency_p99: {max_ms: 5.0, allowance_ms: 15.0}
allowance_note: >
  e2e latency: 15 ms allowance for the shared VM's scheduling stalls (README "Timing
  allowances"); raw figures reported. No reaction bound: SSM acts continuously (ssm check).
