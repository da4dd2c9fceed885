<?xml version="1.0"?>
<opencv_storage>
<format>sensorimotor.TopologicalMap</format>
<version>1</version>
<image_width>1</image_width>
<image_height>1</image_height>
<nodes>
  <_>
    <id>0</id>
    <image type_id="opencv-matrix">
      <rows>1</rows>
      <cols>1</cols>
      <dt>u</dt>
      <data>
        255</data></image></_></nodes>
<links>
  </links>
</opencv_storage>
