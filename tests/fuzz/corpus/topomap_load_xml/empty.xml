<?xml version="1.0"?>
<opencv_storage>
<format>sensorimotor.TopologicalMap</format>
<version>1</version>
<image_width>3</image_width>
<image_height>2</image_height>
<nodes>
  </nodes>
<links>
  </links>
</opencv_storage>
