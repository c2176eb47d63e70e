# Unknown is human (SPEC §7, issue 9): five people around the table, one more than the skeleton
# record and the tracker hold. The skeleton source reports four and flags the frame truncated;
# the fifth, who reaches towards the robot, is still a human to the controller (the camera's
# blob of it is not a non-human obstacle): SSM, never obstacle avoidance. Requirements: SR-03.
name: five_people
requirements: [SR-03]
description: >
  Four people stand around the table out of the robot's reach; a fifth (not in the skeleton
  frames) reaches a hand onto the table 0.3 m from the robot's path. Expect SSM or hold, no
  collision, no SSM violation.
duration_s: 10
seed: 191
kinect: skeleton
robot:
  start_m: [0.30, -0.60, 0.40]
  target_m: [0.30, 0.60, 0.40]
  speed_mps: 0.30
  repeat: true
  dwell_s: 0.3
people:
  - {name: p1, id: 11, torso: [1.60, -1.10, 0.35], head: [1.60, -1.10, 0.82]}
  - {name: p2, id: 12, torso: [1.70, -0.40, 0.35], head: [1.70, -0.40, 0.82]}
  - {name: p3, id: 13, torso: [1.70, 0.50, 0.35], head: [1.70, 0.50, 0.82]}
  - {name: p4, id: 14, torso: [1.60, 1.20, 0.35], head: [1.60, 1.20, 0.82]}
  - name: p5
    id: 15
    facing_deg: 180
    torso:
      - {t_s: 0.0, at_m: [1.25, 0.15, 0.35]}
    head:
      - {t_s: 0.0, at_m: [1.25, 0.15, 0.82]}
    hand_right:
      - {t_s: 0.0, at_m: [1.10, 0.00, 0.05]}
      - {t_s: 2.0, at_m: [1.10, 0.00, 0.05]}
      - {t_s: 3.0, at_m: [0.62, 0.05, 0.05]}
      - {t_s: 6.0, at_m: [0.62, 0.05, 0.05]}
      - {t_s: 7.0, at_m: [1.10, 0.00, 0.05]}
expect:
  collisions: 0
  modes_not_seen: [avoid_obstacle]
  modes_any: [ssm_reduced, hold]
  reaction: off
  e2e_latency_p99: {max_ms: 5.0, allowance_ms: 15.0}
allowance_note: >
  e2e latency: 15 ms allowance for the shared VM's scheduling stalls (README "Timing
  allowances"); raw figures reported.
