# Issue 15's lighting defect: the lights dim to 60 % with a crate in view. Before the lighting
# upkeep, Otsu then picked a threshold between the crate's difference and the dimmed floor's, one
# blob covered the frame from then on, the robot stayed in obstacle escape and never reached its
# target. Now the global gain is measured and applied to the whole background: the crate stays
# one blob of its own size through a step down, a ramp back up and a step brighter, and no
# phantom appears. Steps and a ramp, dimming and brightening, the object in view throughout.
name: lights_dim_to_60
requirements: [SR-06, SR-01]
description: >
  A crate (grey 200 on the grey-90 floor) 0.95 m beside the robot's path; the light gain steps to
  0.6 at t = 2.5 s, ramps back to 1.0 over 1 s from t = 5 s and steps to 1.25 at t = 7.5 s. Expect
  exactly one camera obstacle in 98 % of the frames, its blob area within 1.5x the crate's
  projected area + 2000 px in 98 % of them (no phantom), no collision, the target reached.
duration_s: 11
seed: 2315
kinect: skeleton
robot:
  start_m: [-0.35, -0.60, 0.40]
  target_m: [-0.35, 0.40, 0.40]
  speed_mps: 0.15
obstacles:
  - name: crate
    shape: box
    size_m: [0.25, 0.20, 0.30]
    grey: 200
    path: [0.60, -0.20, 0.0]
lighting:
  - {t_s: 2.5, gain: 0.6}
  - {t_s: 5.0, gain: 1.0, ramp_s: 1.0}
  - {t_s: 7.5, gain: 1.25}
expect:
  collisions: 0
  min_separation_m: 0.05
  reached_target: true
  hazard: none
  camera_obstacles: {min: 1, max: 1, fraction: 0.98}
  camera_phantom: {max_area_ratio: 1.5, margin_px: 2000, fraction: 0.98}
  e2e_latency_p99: {max_ms: 5.0, allowance_ms: 15.0}
allowance_note: >
  e2e latency: 15 ms allowance for the shared VM's scheduling stalls (README "Timing
  allowances"); raw figure reported.
