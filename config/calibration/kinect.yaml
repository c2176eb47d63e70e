%YAML:1.0
---
# Kinect extrinsics of the default cell (OpenCV FileStorage): p_world = world_from_kinect *
# p_kinect, metres. Kinect frame: x right, y down, z along the optical axis. Placeholder for the
# synthetic cell: Kinect 2 m behind the robot base (world x = -2), 1.2 m up, looking along +x.
world_from_kinect: !!opencv-matrix
   rows: 4
   cols: 4
   dt: d
   data: [ 0., 0., 1., -2.0, -1., 0., 0., 0., 0., -1., 0., 1.2, 0., 0., 0., 1. ]
