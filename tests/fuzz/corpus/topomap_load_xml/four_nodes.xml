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
        100 222 121 178 241 228</data></image></_>
  <_>
    <id>1</id>
    <image type_id="opencv-matrix">
      <rows>2</rows>
      <cols>3</cols>
      <dt>u</dt>
      <data>
        110 65 185 170 86 97</data></image></_>
  <_>
    <id>2</id>
    <image type_id="opencv-matrix">
      <rows>2</rows>
      <cols>3</cols>
      <dt>u</dt>
      <data>
        120 164 248 162 187 223</data></image></_>
  <_>
    <id>3</id>
    <image type_id="opencv-matrix">
      <rows>2</rows>
      <cols>3</cols>
      <dt>u</dt>
      <data>
        130 7 56 155 32 92</data></image></_></nodes>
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
    <dual>1</dual></_>
  <_>
    <from>1</from>
    <to>2</to>
    <word>2</word>
    <dual>0</dual></_>
  <_>
    <from>2</from>
    <to>3</to>
    <word>3</word>
    <dual>0</dual></_>
  <_>
    <from>3</from>
    <to>2</to>
    <word>2</word>
    <dual>1</dual></_>
  <_>
    <from>3</from>
    <to>0</to>
    <word>1048575</word>
    <dual>0</dual></_>
  <_>
    <from>2</from>
    <to>1</to>
    <word>4</word>
    <dual>0</dual></_></links>
</opencv_storage>
