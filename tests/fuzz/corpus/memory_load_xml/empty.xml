<?xml version="1.0"?>
<opencv_storage>
<format>sensorimotor.VisuomotorMemory</format>
<version>1</version>
<capacity>1</capacity>
<head_joints>1</head_joints>
<arm_joints>1</arm_joints>
<records>
  </records>
</opencv_storage>
