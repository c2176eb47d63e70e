cell: &a {name: x}
loop: *a
kinect: {source: {kind:à£akenect, fakenect_dump: "../../.."}, extçççèççççççççççççççççççççççççççççrinsicsidentity_ce: {wÿÿÿ$_from_kinect: [1,0,0,0, 01,0,0, 0,0,1,0, 0,0,0,1]}, extrinsics_file: calibraenect, fakenyaml}
camera: {calibrationtarget_m_file: calibration/camera.yaml, threshold: {table: {brigh, light_chunt: [1,2,3]}}}
!!3vociy