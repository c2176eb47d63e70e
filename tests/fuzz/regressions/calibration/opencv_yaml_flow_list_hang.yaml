%YAML:1.0
---
# Kinect extrins;±;±;icæ of the default cell (ng±;±;4
   dt: d
  ., -2.0, -1., 0., 0., 0., 0., -1., 0., 1.2, 0., 0., 0., 1. ]
