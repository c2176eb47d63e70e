# Issue 15, defect 2: single corrupt skeleton records (a non-finite joint) between good ones on
# the DDS skeleton stream, so the stream never goes stale. The DDS receiver rejects each one;
# the rejection must still reach the supervisor as "stream invalid" (with its reason) and stop
# the robot within the budget of a good record (SPEC §8, SR-01), then recover with the hold-off.
# Before issue 15 a rejected sample was only counted: no stop, the robot kept moving beside the
# person.
name: skeleton_corrupt_interleaved
requirements: [SR-01, SR-03]
description: >
  Robot shuttles along x = 0.3; a person stands 0.5 m beside the path. Four times, one or two
  skeleton records (40 ms of the 30 Hz stream) carry a NaN joint, good records before and after.
  Expect a protective stop after each within the bound, recovery, no collision.
duration_s: 11
seed: 1502
kinect: skeleton
robot:
  start_m: [0.30, -0.50, 0.40]
  target_m: [0.30, 0.50, 0.40]
  speed_mps: 0.25
  repeat: true
  dwell_s: 0.3
people:
  - name: bystander
    id: 3
    torso:
      - {t_s: 0.0, at_m: [0.95, 0.00, 0.35]}
faults:
  - {t_s: 2.0, kind: corrupt, stream: kinect, duration_s: 0.04}
  - {t_s: 4.0, kind: corrupt, stream: kinect, duration_s: 0.04}
  - {t_s: 6.0, kind: corrupt, stream: kinect, duration_s: 0.04}
  - {t_s: 8.0, kind: corrupt, stream: kinect, duration_s: 0.04}
expect:
  collisions: 0
  modes_seen: [protective_stop, normal]
  reaction: off
  stop_after_fault: {max_ms: auto, allowance_ms: 10.0}
  e2e_latency_p99: {max_ms: 5.0, allowance_ms: 15.0}
allowance_note: >
  stop after a fault: 10 ms allowance, e2e latency 15 ms, for the shared VM's scheduling
  stalls (README "Timing allowances"); raw figures reported.
