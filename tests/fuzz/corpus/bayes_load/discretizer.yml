%YAML:1.0
---
format: "sensorimotor.Discretizer"
version: 1
prototypes:
   - [ 0., 6.0000000000000005e-02, 2.5000000000000000e-01 ]
   - [ 0., 2.9999999999999999e-01, 1. ]
   - [ 2., 3., 4. ]
