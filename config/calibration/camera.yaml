%YAML:1.0
---
# Overhead camera calibration of the default cell, in OpenCV FileStorage format (as written by
# cv::calibrateCamera tooling), plus the extrinsics. Placeholder values for the synthetic cell:
# an undistorted 1280x960 camera, f = 1100 px, principal point at the centre, and the paper's
# eq. 3 pose written for cellguard's z-up world (drivers/camera/include/.../calibration.hpp):
# camera centre at (0.105, -0.428, 1.8) m looking straight down.
image_width: 1280
image_height: 960
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1100., 0., 640., 0., 1100., 480., 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0., 0., 0., 0., 0. ]
# X_camera = camera_from_world * X_world, metres.
camera_from_world: !!opencv-matrix
   rows: 4
   cols: 4
   dt: d
   data: [ 0., 1., 0., 0.428, 1., 0., 0., -0.105, 0., 0., -1., 1.8, 0., 0., 0., 1. ]
