%YAML:1.0
---
format: "sensorimotor.MotorVocabulary"
version: 1
mean:
   - -3.1607517448962296e-03
   - 3.4080373694082872e-01
scale:
   - 8.1144470373075039e-01
   - 2.9783697954962545e+00
zero_band:
   - 2.2517801572030657e-01
   - 1.0812510842444898e+00
outlier_distance: 2.2675932048259693e+00
compactness: 1.7139929808576369e+01
training_outliers: 0.
words:
   -
      label: back left
      t_y: -4.9313325872844122e-01
      omega_z: 4.3250043369779592e+00
      support: 8.
   -
      label: front
      t_y: 9.0071206288122629e-01
      omega_z: -2.6444911390660580e-01
      support: 11.
   -
      label: back right
      t_y: -5.5068992492844071e-01
      omega_z: -1.9515438486023766e+00
      support: 11.
