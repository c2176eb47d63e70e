cell: &a {name: x}
loop: *a
kinect: {source: {kind: fakenect, fakenect_dump: "../../.."}, extrinsics: {world_from_kinect: [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]}, extrinsics_file: calibration/kinect.yaml}
camera: {calibration_file: calibration/camera.yaml, threshold: {table: {brightness_max: [1, 2], threshold: [3], light_count: [1,2,3]}}}
