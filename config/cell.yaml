# cellguard cell configuration (SPEC §9, SR-09). One file per cell; `cellguard check-config FILE`
# validates it, `cellguard run --config FILE` runs it, and this file is compiled into the binary
# as the default (`cellguard run` with no --config). Every key is checked: an unknown key is an
# error. Units are in the key names; durations are in milliseconds. Relative paths are relative
# to this file. Omitted keys take the documented defaults (core/params.hpp, rt/params.hpp,
# drivers/*/params.hpp, drivers/dds/.../params.hpp, drivers/robot/.../params.hpp).
#
# This default runs the synthetic cell: rendered camera and depth images, the simulated robot.

cell:
  name: demo-cell

loop:
  period_ms: 1.0                 # 1 kHz control loop (core and rt share this key)
  priority: 80                   # SCHED_FIFO priority
  cpu: -1                        # no pinning
  realtime_mode: permissive      # this default must run on a desktop; production: enforce
  max_consecutive_overruns: 10
  overrun_clear_ticks: 100
  heartbeat_timeout_ms: 250
  allocation_guard_strict: true

evidence:
  path: cellguard-evidence.json  # timing evidence (SR-12), written at exit
  write_period_ms: 1000

record:
  path: ""                       # binary record log for replay (SR-11); "" = off

watchdog:
  camera: {max_age_ms: 100, required: true}
  kinect: {max_age_ms: 100, required: true}
  robot: {max_age_ms: 20, required: true}
  external_skeleton: {max_age_ms: 100, required: false}
  future_tolerance_ms: 5
  recovery_holdoff_ms: 500

tracker:
  sigma0_m: 0.010
  init_interval_s: 0.0333333
  noise_model: white_acceleration   # constant | white_acceleration
  q_pos_m2: 1.0e-5
  q_vel_m2ps2: 1.0e-5
  sigma_accel_mps2: 4.0
  meas_sigma_m: 0.020
  gate_chi2: 16.27
  reinit_after_rejects: 3
  joint_timeout_ms: 300
  track_timeout_ms: 500
  max_update_dt_s: 1.0
  association_gate_m: 0.6
  min_confidence: 0.2
  max_prediction_ms: 200
  trigger_sigma_accel_mps2: 0.05 # the head's slow filter: tells a sustained lean-in from velocity noise

danger:
  rho_m: 0.8
  f_head_mps: 0.10
  f_arm_mps: 0.25
  classify_margin_m: 0.10
  di_exit_ratio: 0.8
  di_sigma_k: 3.0                # head trigger: DI - k sigma_DI > F (noise-gated, SR-04)
  robot_speed_sigma_mps: 0.01    # noise of the robot's measured TCP velocity

strategy:
  escape_distance_m: 0.10
  escape_speed_ratio: 0.5
  escape_min_speed_mps: 0.05
  escape_hysteresis_m: 0.02
  head_k_shape: 6.0
  head_v0_mps: 0.2               # eq. 30 v0 in m/s (SPEC §7): a head closing at 0.2 m/s gets half the speed
  head_retreat_min_ms: 200
  arm_deflect_min_ms: 200
  hold_off_ms: 1000
  movement_area_margin_m: 0.25
  arm_c: 5.0
  replan_margin_m: 0.25
  replan_reach_m: 0.02
  replan_timeout_ms: 10000
  replan_workspace_max_m: 1.3    # way points within this radius of the robot base ...
  replan_workspace_min_m: 0.15   # ... and outside this square keep-out around it; else hold

ssm:
  # ISO/TS 15066 speed and separation monitoring on every human point against every robot point:
  # A protective stop brakes along the path: for a robot point at speed v closing at v_c,
  # S_p = v_h (t_r + v/a) + v_c (t_r + v/(2a)) + c + z_d + z_r, a = min(a_stop, v_max / t_s).
  human_speed: constant          # constant (ISO 13855) | measured (closing speed + k_sigma sigma_v)
  v_h_constant_mps: 1.6          # ISO 13855 walking speed
  v_h_near_mps: 2.0              # ISO 13855, closer than v_h_near_distance_m
  v_h_near_distance_m: 0.5
  k_sigma: 2.0                   # measured: + k sigma_v; Z_d: + k sigma_pos (both models)
  new_track_ms: 300              # measured: a joint (re)initialised this recently moves at the constant speed
  v_h_min_mps: 0.0               # measured: floor on the closing speed
  t_r_s: 0.05                    # loop + link deadline + robot controller; >= link.override_deadline_ms
  t_s_s: 0.5                     # stopping time from limits.max_tcp_speed_mps; >= max speed / a_stop
  a_stop_mps2: 2.0               # deceleration the robot guarantees in a protective stop
  c_m: 0.10
  z_d_m: 0.05
  z_r_m: 0.02
  radius_head_m: 0.12            # body surface around the tracked bones
  radius_arm_m: 0.06
  radius_body_m: 0.15

limits:
  max_tcp_speed_mps: 1.0
  max_position_m: 10.0
  max_input_speed_mps: 10.0

camera:
  enabled: true
  # Source: "synthetic" (rendered from the simulated cell), a V4L2 device ("/dev/video0",
  # "v4l2:0"), a GStreamer pipeline ("gst:..."), a video or image-sequence file ("file:x.avi",
  # "frames/%04d.png"), or shared memory written by the HIL rig ("shm:NAME").
  source: synthetic
  synthetic: {fps: 30, noise_sigma: 2.0, seed: 1}   # used when source is synthetic
  calibration_file: calibration/camera.yaml
  capture_latency_ms: 0.0
  pyramid_levels: 1
  # Learned once from N frames at start (the cell clear), then kept up: a running average at
  # pixels outside every detection grown by guard_px (what is detected is never learned).
  background: {frames: 30, skip: 0, stride: 1, update_rate: 0.02, guard_px: 5}
  threshold:
    policy: otsu                 # fixed | table | otsu
    fixed: 30.0
    otsu_floor: 25.0
    otsu_ceiling: 30.0           # Otsu never less sensitive than the fixed threshold
    table:
      brightness_max: [85.0, 170.0, 256.0]
      threshold: [90.0, 86.0, 78.0]
      light_count: [2, 3, 4]
  morphology: {kernel_px: 3, shape: rect, iterations: 1}
  min_area_px: 150
  plane_z_m: 0.4                 # working plane: the TCP's working height (blobs are back-projected here)
  # A global light change is measured as one gain and applied to the whole background (objects
  # in view stay detected); a change no gain explains makes the camera blind (a stop), never clear.
  lighting: {compensate: true, agreement: 0.7, global_fraction: 0.5}
  health:
    frozen_frames: 2
    empty_frames: 3
    stall_timeout_ms: 500
    reopen_backoff_min_ms: 100
    reopen_backoff_max_ms: 5000

kinect:
  enabled: true
  source:
    kind: synthetic              # freenect | fakenect | shm | synthetic
    device_index: 0
    fakenect_dump: ""
    shm_name: cellguard_kinect
  extrinsics_file: calibration/kinect.yaml
  background: {mode: none}

link:
  domain_id: 0                   # one cell per domain...
  partition: demo-cell           # ...or per partition
  naming: cellguard              # cellguard | ros2 (topics rt/cellguard/..., types cellguard_msgs::msg::dds_::X_)
  dds_config: ""                 # Cyclone XML or file:// URI; "" = Cyclone defaults / CYCLONEDDS_URI
  override_deadline_ms: 20
  override_lease_ms: 50
  robot_state_deadline_ms: 20
  diagnostics_period_ms: 100
  publish_safety_state: true
  publish_obstacles: false
  publish_skeletons: false
  subscribe_obstacles: false
  subscribe_skeletons: false
  subscribe_external_skeletons: false
  shared_clock: false            # true: DDS peers share this host's monotonic clock (same host / PTP)
  security:                      # DDS Security (SR-13): only the cell's controller commands the robot
    enabled: true                # false = plain DDS, lab use only (config/lab-unsecured.yaml), said loudly
    # The cell's PKI, beside this file: made by toolchain/make-pki.sh config/security (the README's
    # two commands make it when missing; never committed). {role} is the identity the process
    # runs as: controller (cellguard run), robot (cellguard-robot), hil-rig, monitor, ...
    identity_ca: security/identity_ca.pem
    permissions_ca: security/permissions_ca.pem
    governance: security/governance.p7s   # security/governance_encrypt.p7s with crypto: encrypt
    identity_certificate: security/{role}/identity.pem
    private_key: security/{role}/identity_key.pem
    permissions: security/{role}/permissions.p7s
    crypto: sign                 # sign | encrypt (must match the governance document)

robot_interface:
  adapter: sim                   # sim | log
  period_ms: 1.0                 # 1 kHz robot cycle and state (set to the real robot's cycle)
  resume_holdoff_ms: 200
  max_tcp_speed_mps: 1.0
  state_period_ms: 0             # periodic JSON state lines; 0 = off
  trajectory_file: ""            # CSV trajectory log for the HIL; "" = off
  sim:
    start_m: [0.3, -0.3, 0.4]
    target_m: [0.6, 0.3, 0.4]
    nominal_speed_mps: 0.25
    accel_mps2: 1.0
    stop_decel_mps2: 2.0
    repeat: true
    dwell_ms: 500
    velocity_capable: true
    base_m: [0.0, 0.0, 0.0]
    link_radius_m: 0.06          # one link capsule base -> TCP (and the tool ball) in the robot state
    tool_radius_m: 0.05
  log:
    tcp_pos_m: [0.5, 0.0, 0.4]
    velocity_capable: false
