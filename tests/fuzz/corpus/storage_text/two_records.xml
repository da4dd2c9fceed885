<?xml version="1.0"?>
<opencv_storage>
<format>sensorimotor.VisuomotorMemory</format>
<version>1</version>
<capacity>4</capacity>
<head_joints>2</head_joints>
<arm_joints>3</arm_joints>
<records>
  <_>
    <salient_point>
      1.2500000000000000e+01 7.2500000000000000e+00</salient_point>
    <salient_speed>31.</salient_speed>
    <crop_offset>
      -1 -1</crop_offset>
    <head_posture type_id="opencv-matrix">
      <rows>1</rows>
      <cols>2</cols>
      <dt>d</dt>
      <data>
        0. -2.0000000000000001e-01</data></head_posture>
    <arm_posture type_id="opencv-matrix">
      <rows>1</rows>
      <cols>3</cols>
      <dt>d</dt>
      <data>
        2.9999999999999999e-01 0. 3.3333333333333331e-01</data></arm_posture>
    <arm_speed>5.0000000000000003e-02</arm_speed>
    <time_s>1.5000000000000000e+00</time_s>
    <correlation>8.7500000000000000e-01</correlation>
    <body_image type_id="opencv-matrix">
      <rows>2</rows>
      <cols>3</cols>
      <dt>"3u"</dt>
      <data>
        3 5 200 13 5 201 23 5 202 3 25 201 13 25 202 23 25 203</data></body_image>
    <body_mask type_id="opencv-matrix">
      <rows>2</rows>
      <cols>3</cols>
      <dt>u</dt>
      <data>
        255 0 0 0 255 0</data></body_mask></_>
  <_>
    <salient_point>
      1.3500000000000000e+01 6.2500000000000000e+00</salient_point>
    <salient_speed>32.</salient_speed>
    <crop_offset>
      -1 -1</crop_offset>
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
    <time_s>2.7500000000000000e+00</time_s>
    <correlation>7.7500000000000002e-01</correlation>
    <body_image type_id="opencv-matrix">
      <rows>3</rows>
      <cols>2</cols>
      <dt>"3u"</dt>
      <data>
        3 5 200 13 5 201 3 25 201 13 25 202 3 45 202 13 45 203</data></body_image>
    <body_mask type_id="opencv-matrix">
      <rows>3</rows>
      <cols>2</cols>
      <dt>u</dt>
      <data>
        255 0 0 255 0 0</data></body_mask></_></records>
</opencv_storage>
