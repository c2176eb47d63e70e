cell: {name: t}
camera: {enabled: false}
kinect: {enabled: false}
watchdog: {camera: {required: false}, kinect: {required: false}}
link: {security: {enabled: false}}
