# cellguard LAB cell: plain DDS, NO security. Anyone who can reach this network can command the
# robot and spoof the safety state (issue 11). For a bench without a PKI, a ROS 2 node or Cyclone's
# own tools only; `cellguard run` and `cellguard-robot` say so loudly at start-up. A real cell
# uses config/cell.yaml (secured; its PKI made by toolchain/make-pki.sh config/security).
#
# Everything not written here takes the module defaults (the params headers, config/REFERENCE
# or config/cell.yaml's comments): synthetic sensors and the simulated robot, as the demo cell.

cell:
  name: lab-unsecured

loop:
  realtime_mode: permissive

camera:
  source: synthetic
  calibration_file: calibration/camera.yaml

kinect:
  source: {kind: synthetic}
  extrinsics_file: calibration/kinect.yaml

link:
  partition: lab-unsecured       # apart from the secured demo cell's partition
  security:
    enabled: false               # plain DDS: lab use only

robot_interface:
  adapter: sim
