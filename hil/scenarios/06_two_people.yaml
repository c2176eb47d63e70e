# Two people (issue 9/15): the head reaction on a head only the Kinect sees, and SSM against a hand
# only the overhead camera sees.
# - Head (SR-04): anna's head surface within rho with a true DI > F, observed by either sensor (her
#   head stays outside the overhead camera's image for most of the lean; the Kinect tracks it), to
#   the head strategy. The Kinect-only hazard takes the person's class from the highest part whose
#   surface is within rho, not the joint nearest the robot.
# - Hand (SR-03, SPEC §7 unknown is human): the Kinect sees only ben's head (his other joints are
#   outside its view), so core has no joint for the hand he reaches in from behind the robot; the
#   camera's blob of it holds no joint. Core takes a blob within reach of a person whose hand the
#   Kinect does not see for that hand (here 0.70 m from his head, reach 1.30 m + margins): a human
#   of unknown speed (SSM on the blob's footprint at the constant speed), not a thing
#   (core/README "Unknown is human"). Before that rule (main @b2e1644) the truthful judge found
#   950-985 ms of SSM violation under the constant model (worst deficit 0.17-0.19 m, the TCP
#   resuming at 0.25 m/s 0.32 m from the hand); with it, 0 ms under both models.
# Beyond the paper: two people at once. One leans the head over the table near the robot's
# target, the other reaches a hand in behind the robot from the other side of the table. Both
# are tracked (two skeletons per frame); the most restrictive strategy wins (SPEC §7).
# Person A stands at y = 0.25: her head enters the overhead camera's image only late in the lean
# (~2.4 s), so until then the head is the Kinect's alone.
name: two_people
requirements: [SR-03, SR-04]
description: >
  Person A (from +x) leans the head in near the path, person B (from -x, seen from behind by
  the Kinect) reaches in. Expect human strategies (hold/retreat/SSM), no collision.
duration_s: 14
seed: 62
kinect: skeleton
robot:
  start_m: [0.30, -0.60, 0.40]
  target_m: [0.30, 0.55, 0.40]
  speed_mps: 0.25
people:
  - name: anna
    id: 1
    facing_deg: 180
    torso:
      - {t_s: 0.0, at_m: [1.30, 0.25, 0.35]}
      - {t_s: 1.5, at_m: [1.30, 0.25, 0.35]}
      - {t_s: 2.5, at_m: [1.05, 0.25, 0.30]}
      - {t_s: 5.0, at_m: [1.05, 0.25, 0.30]}
      - {t_s: 6.0, at_m: [1.30, 0.25, 0.35]}
    head:
      - {t_s: 0.0, at_m: [1.25, 0.25, 0.80]}
      - {t_s: 1.5, at_m: [1.25, 0.25, 0.80]}
      - {t_s: 2.5, at_m: [0.62, 0.25, 0.52]}
      - {t_s: 5.0, at_m: [0.62, 0.25, 0.52]}
      - {t_s: 6.0, at_m: [1.25, 0.25, 0.80]}
  - name: ben
    id: 2
    facing_deg: 0
    torso:
      - {t_s: 0.0, at_m: [-0.75, -0.40, 0.35]}
    head:
      - {t_s: 0.0, at_m: [-0.75, -0.40, 0.82]}
    hand_right:
      - {t_s: 0.0, at_m: [-0.60, -0.30, 0.05]}
      - {t_s: 3.0, at_m: [-0.60, -0.30, 0.05]}
      - {t_s: 4.0, at_m: [-0.05, -0.35, 0.38]}
      - {t_s: 7.0, at_m: [-0.05, -0.35, 0.38]}
      - {t_s: 8.0, at_m: [-0.60, -0.30, 0.05]}
expect:
  collisions: 0
  min_separation_m: 0.05
  reached_target: true
  modes_seen: [hold]
  # SR-04's trigger: anna's head surface within rho with a true DI > F, observed by either sensor
  # (her head leaves the overhead camera's image for most of the lean; the Kinect tracks it);
  # the head strategy's own modes (ssm_reduced is SR-03's response, not the head reaction).
  reaction: {max_ms: auto, allowance_ms: 15.0, modes: [head_retreat, hold], hazard_of: anna, part: head, onset: danger_index}
  e2e_latency_p99: {max_ms: 5.0, allowance_ms: 15.0}
allowance_note: >
  reaction and e2e latency: 15 ms allowance each for the shared VM's scheduling stalls
  (README "Timing allowances"); raw figures reported.
