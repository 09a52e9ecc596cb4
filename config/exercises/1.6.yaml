# Lab 3, exercise 1.6: Cartesian PD + gravity compensation (step reference)
exercise: "1.6"
title: "Cartesian PD + gravity compensation (step reference)"
controller:
  kind: cartesian_pd_gravity
  gains: { kx: [1000, 1000, 1000], dx: [300, 300, 300], kq: [50], dq: [10] }
position: { type: step, offset: [0.0, 0.0, 0.1], time: 2.0 }
q0: [0.0, -1.0, 1.0, 0.5, 0.0, 0.5]
duration: 5.0
