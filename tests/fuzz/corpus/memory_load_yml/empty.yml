%YAML:1.0
---
format: "sensorimotor.VisuomotorMemory"
version: 1
capacity: 1
head_joints: 1
arm_joints: 1
records:
   []
