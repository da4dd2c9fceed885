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
         data: [ 100, 222, 121, 178, 241, 228 ]
   -
      id: 1
      image: !!opencv-matrix
         rows: 2
         cols: 3
         dt: u
         data: [ 110, 65, 185, 170, 86, 97 ]
   -
      id: 2
      image: !!opencv-matrix
         rows: 2
         cols: 3
         dt: u
         data: [ 120, 164, 248, 162, 187, 223 ]
   -
      id: 3
      image: !!opencv-matrix
         rows: 2
         cols: 3
         dt: u
         data: [ 130, 7, 56, 155, 32, 92 ]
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
   -
      from: 1
      to: 2
      word: 2
      dual: 0
   -
      from: 2
      to: 3
      word: 3
      dual: 0
   -
      from: 3
      to: 2
      word: 2
      dual: 1
   -
      from: 3
      to: 0
      word: 1048575
      dual: 0
   -
      from: 2
      to: 1
      word: 4
      dual: 0
