# Issue 15, defect 1: a forearm lies right across the robot's path (its camera rectangle, grown
# by the re-plan margin, spans the path, so no single via corner has both legs clear). The
# person stands beside the table, shoulder and head outside the overhead camera's view; the
# robot closes in on the arm faster than F_h, is deflected (SR-05), and once clear re-plans a
# way around the hand's end of the arm (visibility graph over the grown rectangles, within the
# reach limits) to its original target. Before issue 15 the deflection circled the hand inside
# the rectangle and `replan` never appeared (measured on this scenario: 0 re-plans before, 2
# after; the robot got past the arm only by the deflection's circling, 2.1 s later).
# Geometry: the simulated robot has one link from its base (the origin) to the TCP. The arm lies
# across the path on the other side of the base from the start (y > 0, start y < 0), so the link
# never sweeps under the arm on the way in; the arm is held over the table (z 0.55-0.60), so the
# link to the far target passes below it with room.
name: arm_across_path_replan
requirements: [SR-05, SR-03]
description: >
  Robot runs +y along x = 0.3 at 0.3 m/s; a right forearm comes in from +x and lies diagonally
  across the path (elbow (0.55, 0.02), hand (0.10, 0.38), z 0.55-0.60) for 10 s: its grown
  rectangle is deeper than any one via corner can clear. Expect arm deflection, a re-planned path
  around the hand, the original target reached, no collision.
duration_s: 16
seed: 1501
kinect: skeleton
robot:
  start_m: [0.30, -0.60, 0.40]
  target_m: [0.30, 0.90, 0.40]
  speed_mps: 0.30
people:
  - name: operator
    id: 1
    facing_deg: 180
    torso:
      - {t_s: 0.0, at_m: [1.30, 0.25, 0.35]}
    head:
      - {t_s: 0.0, at_m: [1.30, 0.25, 0.82]}
    hand_right:
      - {t_s: 0.0, at_m: [1.10, 0.15, 0.05]}
      - {t_s: 0.2, at_m: [1.10, 0.15, 0.05]}
      - {t_s: 1.0, at_m: [0.10, 0.38, 0.55]}
      - {t_s: 11.0, at_m: [0.10, 0.38, 0.55]}
      - {t_s: 12.0, at_m: [1.10, 0.15, 0.05]}
    elbow_right:
      - {t_s: 0.0, at_m: [1.20, 0.12, 0.33]}
      - {t_s: 0.2, at_m: [1.20, 0.12, 0.33]}
      - {t_s: 1.0, at_m: [0.55, 0.02, 0.60]}
      - {t_s: 11.0, at_m: [0.55, 0.02, 0.60]}
      - {t_s: 12.0, at_m: [1.20, 0.12, 0.33]}
expect:
  collisions: 0
  min_separation_m: 0.05
  reached_target: true
  modes_seen: [arm_deflect, replan]
  reaction: {max_ms: auto, allowance_ms: 15.0, modes: [arm_deflect], hazard_of: operator, part: arm, onset: danger_index}
  e2e_latency_p99: {max_ms: 5.0, allowance_ms: 15.0}
allowance_note: >
  reaction and e2e latency: 15 ms allowance each for the shared VM's scheduling stalls
  (README "Timing allowances"); raw figures reported.
