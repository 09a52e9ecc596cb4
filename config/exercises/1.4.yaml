# Lab 3, exercise 1.4: Cartesian space PD control
exercise: "1.4"
title: "Cartesian space PD control"
controller:
  kind: cartesian_pd
  gains: { kx: [1000, 1000, 1000], dx: [300, 300, 300] }
position: { type: sine }
q0: [0.0, -1.0, 1.0, 0.5, 0.0, 0.5]
duration: 5.0
