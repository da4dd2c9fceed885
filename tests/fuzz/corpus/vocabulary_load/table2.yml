%YAML:1.0
---
format: "sensorimotor.MotorVocabulary"
version: 1
mean:
   - 3.7658189007804504e-03
   - 6.5867449960099293e-03
scale:
   - 8.2363278257647243e-01
   - 2.9780041140414579e+00
zero_band:
   - 2.5412234497004427e-01
   - 1.1199384559722845e+00
outlier_distance: 5.7454208552162989e-01
compactness: 9.9029582410663153e+00
training_outliers: 0.
words:
   -
      label: left turn
      t_y: -8.1057109258955238e-03
      omega_z: 4.4797538238891379e+00
      support: 30.
   -
      label: right turn
      t_y: 1.0979362529747971e-02
      omega_z: -4.3247590960152760e+00
      support: 30.
   -
      label: stopped
      t_y: -1.7386857753006846e-02
      omega_z: -6.0200741038110059e-02
      support: 30.
   -
      label: front
      t_y: 1.0007156563622150e+00
      omega_z: 3.0862710329631712e-02
      support: 30.
   -
      label: back
      t_y: -1.0164893798801771e+00
      omega_z: 1.2779118517245247e-01
      support: 30.
   -
      label: back left
      t_y: -1.0004983322644347e+00
      omega_z: 3.9030830907259557e+00
      support: 30.
   -
      label: back right
      t_y: -9.5919289850340450e-01
      omega_z: -3.6889455875067054e+00
      support: 30.
   -
      label: front left
      t_y: 1.0086667571958317e+00
      omega_z: 2.0864938972018461e+00
      support: 30.
   -
      label: front right
      t_y: 1.0152037733461483e+00
      omega_z: -2.4947985777948425e+00
      support: 30.
