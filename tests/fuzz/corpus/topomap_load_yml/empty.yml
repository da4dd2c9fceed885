%YAML:1.0
---
format: "sensorimotor.TopologicalMap"
version: 1
image_width: 3
image_height: 2
nodes:
   []
links:
   []
