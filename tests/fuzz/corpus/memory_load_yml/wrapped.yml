%YAML:1.0
---
format: "sensorimotor.VisuomotorMemory"
version: 1
capacity: 2
head_joints: 2
arm_joints: 3
records:
   -
      salient_point:
         - 13.
         - 6.7500000000000000e+00
      salient_speed: 3.1500000000000000e+01
      crop_offset:
         - -1
         - 0
      head_posture: !!opencv-matrix
         rows: 1
         cols: 2
         dt: d
         data: [ 5.0000000000000003e-02, -2.0000000000000001e-01 ]
      arm_posture: !!opencv-matrix
         rows: 1
         cols: 3
         dt: d
         data: [ 2.9999999999999999e-01, -2.0000000000000001e-01,
             3.3333333333333331e-01 ]
      arm_speed: 5.5000000000000004e-01
      time_s: 10.
      correlation: 8.2499999999999996e-01
      body_image: !!opencv-matrix
         rows: 1
         cols: 2
         dt: "3u"
         data: [ 3, 5, 200, 13, 5, 201 ]
      body_mask: !!opencv-matrix
         rows: 1
         cols: 2
         dt: u
         data: [ 255, 255 ]
   -
      salient_point:
         - 1.3500000000000000e+01
         - 6.2500000000000000e+00
      salient_speed: 32.
      crop_offset:
         - -1
         - 0
      head_posture: !!opencv-matrix
         rows: 1
         cols: 2
         dt: d
         data: [ 1.0000000000000001e-01, -2.0000000000000001e-01 ]
      arm_posture: !!opencv-matrix
         rows: 1
         cols: 3
         dt: d
         data: [ 2.9999999999999999e-01, -4.0000000000000002e-01,
             3.3333333333333331e-01 ]
      arm_speed: 1.0500000000000000e+00
      time_s: 20.
      correlation: 7.7500000000000002e-01
      body_image: !!opencv-matrix
         rows: 1
         cols: 3
         dt: "3u"
         data: [ 3, 5, 200, 13, 5, 201, 23, 5, 202 ]
      body_mask: !!opencv-matrix
         rows: 1
         cols: 3
         dt: u
         data: [ 255, 255, 0 ]
