<?xml version="1.0"?>
<opencv_storage>
<format>sensorimotor.TopologicalMap</format>
<version>1</version>
<image_width>3</image_width>
<image_height>2</image_height>
<nodes>
  <_>
    <id>0</id>
    <image type_id="opencv-matrix">
      <rows>2</rows>
      <cols>3</cols>
      <dt>u</dt>
      <data>
        10 99 63 248 100 125</data></image></_>
  <_>
    <id>1</id>
    <image type_id="opencv-matrix">
      <rows>2</rows>
      <cols>3</cols>
      <dt>u</dt>
      <data>
        20 198 126 240 201 250</data></image></_></nodes>
<links>
  <_>
    <from>0</from>
    <to>1</to>
    <word>0</word>
    <dual>0</dual></_>
  <_>
    <from>1</from>
    <to>0</to>
    <word>1</word>
    <dual>1</dual></_></links>
</opencv_storage>
