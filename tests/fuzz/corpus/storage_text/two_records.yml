%YAML:1.0
---
format: "sensorimotor.VisuomotorMemory"
version: 1
capacity: 4
head_joints: 2
arm_joints: 3
records:
   -
      salient_point:
         - 1.2500000000000000e+01
         - 7.2500000000000000e+00
      salient_speed: 31.
      crop_offset:
         - -1
         - -1
      head_posture: !!opencv-matrix
         rows: 1
         cols: 2
         dt: d
         data: [ 0., -2.0000000000000001e-01 ]
      arm_posture: !!opencv-matrix
         rows: 1
         cols: 3
         dt: d
         data: [ 2.9999999999999999e-01, 0., 3.3333333333333331e-01 ]
      arm_speed: 5.0000000000000003e-02
      time_s: 1.5000000000000000e+00
      correlation: 8.7500000000000000e-01
      body_image: !!opencv-matrix
         rows: 2
         cols: 3
         dt: "3u"
         data: [ 3, 5, 200, 13, 5, 201, 23, 5, 202, 3, 25, 201, 13, 25,
             202, 23, 25, 203 ]
      body_mask: !!opencv-matrix
         rows: 2
         cols: 3
         dt: u
         data: [ 255, 0, 0, 0, 255, 0 ]
   -
      salient_point:
         - 1.3500000000000000e+01
         - 6.2500000000000000e+00
      salient_speed: 32.
      crop_offset:
         - -1
         - -1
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
      time_s: 2.7500000000000000e+00
      correlation: 7.7500000000000002e-01
      body_image: !!opencv-matrix
         rows: 3
         cols: 2
         dt: "3u"
         data: [ 3, 5, 200, 13, 5, 201, 3, 25, 201, 13, 25, 202, 3, 45,
             202, 13, 45, 203 ]
      body_mask: !!opencv-matrix
         rows: 3
         cols: 2
         dt: u
         data: [ 255, 0, 0, 255, 0, 0 ]
