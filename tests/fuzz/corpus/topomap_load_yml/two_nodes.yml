%YAML:1.0
---
format: "sensorimotor.TopologicalMap"
version: 1
image_width: 3
image_height: 2
nodes:
   -
      id: 0
      image: !!opencv-matrix
         rows: 2
         cols: 3
         dt: u
         data: [ 10, 99, 63, 248, 100, 125 ]
   -
      id: 1
      image: !!opencv-matrix
         rows: 2
         cols: 3
         dt: u
         data: [ 20, 198, 126, 240, 201, 250 ]
links:
   -
      from: 0
      to: 1
      word: 0
      dual: 0
   -
      from: 1
      to: 0
      word: 1
      dual: 1
