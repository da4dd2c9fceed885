%YAML:1.0
---
format: "sensorimotor.TopologicalMap"
version: 1
image_width: 1
image_height: 1
nodes:
   -
      id: 0
      image: !!opencv-matrix
         rows: 1
         cols: 1
         dt: u
         data: [ 255 ]
links:
   []
