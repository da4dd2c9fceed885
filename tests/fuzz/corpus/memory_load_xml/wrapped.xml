<?xml version="1.0"?>
<opencv_storage>
<format>sensorimotor.VisuomotorMemory</format>
<version>1</version>
<capacity>2</capacity>
<head_joints>2</head_joints>
<arm_joints>3</arm_joints>
<records>
  <_>
    <salient_point>
      13. 6.7500000000000000e+00</salient_point>
    <salient_speed>3.1500000000000000e+01</salient_speed>
    <crop_offset>
      -1 0</crop_offset>
    <head_posture type_id="opencv-matrix">
      <rows>1</rows>
      <cols>2</cols>
      <dt>d</dt>
      <data>
        5.0000000000000003e-02 -2.0000000000000001e-01</data></head_posture>
    <arm_posture type_id="opencv-matrix">
      <rows>1</rows>
      <cols>3</cols>
      <dt>d</dt>
      <data>
        2.9999999999999999e-01 -2.0000000000000001e-01
        3.3333333333333331e-01</data></arm_posture>
    <arm_speed>5.5000000000000004e-01</arm_speed>
    <time_s>10.</time_s>
    <correlation>8.2499999999999996e-01</correlation>
    <body_image type_id="opencv-matrix">
      <rows>1</rows>
      <cols>2</cols>
      <dt>"3u"</dt>
      <data>
        3 5 200 13 5 201</data></body_image>
    <body_mask type_id="opencv-matrix">
      <rows>1</rows>
      <cols>2</cols>
      <dt>u</dt>
      <data>
        255 255</data></body_mask></_>
  <_>
    <salient_point>
      1.3500000000000000e+01 6.2500000000000000e+00</salient_point>
    <salient_speed>32.</salient_speed>
    <crop_offset>
      -1 0</crop_offset>
    <head_posture type_id="opencv-matrix">
      <rows>1</rows>
      <cols>2</cols>
      <dt>d</dt>
      <data>
        1.0000000000000001e-01 -2.0000000000000001e-01</data></head_posture>
    <arm_posture type_id="opencv-matrix">
      <rows>1</rows>
      <cols>3</cols>
      <dt>d</dt>
      <data>
        2.9999999999999999e-01 -4.0000000000000002e-01
        3.3333333333333331e-01</data></arm_posture>
    <arm_speed>1.0500000000000000e+00</arm_speed>
    <time_s>20.</time_s>
    <correlation>7.7500000000000002e-01</correlation>
    <body_image type_id="opencv-matrix">
      <rows>1</rows>
      <cols>3</cols>
      <dt>"3u"</dt>
      <data>
        3 5 200 13 5 201 23 5 202</data></body_image>
    <body_mask type_id="opencv-matrix">
      <rows>1</rows>
      <cols>3</cols>
      <dt>u</dt>
      <data>
        255 255 0</data></body_mask></_></records>
</opencv_storage>
