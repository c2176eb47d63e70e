# Beyond the paper's fixed lighting: a light is switched off (gain 0.8, the paper's 4 -> 3
# lights) and later the lighting brightens (gain 1.15 over 1 s), with a crate on the table
# outside the robot's danger distance. Global vision (background difference, Otsu with a
# floor) must keep detecting the crate, exactly one blob, and must not invent obstacles from
# the brightness change (a phantom obstacle near the robot would stop it); the robot finishes.
name: lighting_change
requirements: [SR-06]
description: >
  A crate 0.85 m from the robot's path; the light gain steps to 0.8 at t = 3 s and ramps to
  1.15 at t = 7 s. Expect exactly one camera obstacle in 98 % of the frames, its blob area within
  1.5x the crate's projected area + 2000 px (no phantom) in 98 % of them, no collision, the
  target reached.
duration_s: 11
seed: 131
kinect: skeleton
robot:
  start_m: [-0.35, -0.60, 0.40]
  target_m: [-0.35, 0.40, 0.40]
  speed_mps: 0.15
obstacles:
  - name: crate
    shape: box
    size_m: [0.20, 0.20, 0.30]
    grey: 200
    path: [0.60, 0.00, 0.0]
lighting:
  - {t_s: 7.0, gain: 1.15, ramp_s: 1.0}
faults:
  - {t_s: 3.0, kind: lighting, gain: 0.8}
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
