name: fuzz_minimal
duration_s: 1
kinect: skeleton
robot: {start_m: [0.3, -0.3, 0.4], target_m: [0.6, 0.3, 0.4], speed_mps: 0.25}
expect: {collisions: 0}
