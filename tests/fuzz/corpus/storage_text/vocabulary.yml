%YAML:1.0
---
format: "sensorimotor.MotorVocabulary"
version: 1
mean:
   - 1.
   - 0.
scale:
   - 1.
   - 1.
zero_band:
   - 2.5000000000000000e-01
   - 0.
outlier_distance: 0.
compactness: 0.
training_outliers: 0.
words:
   -
      label: front
      t_y: 1.
      omega_z: 0.
      support: 1.
