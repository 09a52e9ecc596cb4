# Lab 3, exercise 3.6: Full 6D task-space inverse dynamics
exercise: "3.6"
title: "Full 6D task-space inverse dynamics"
controller:
  kind: id_6d
  gains: { kx: [1000, 1000, 1000], dx: [300, 300, 300], ko: [800, 800, 800], do: [30, 30, 30] }
  rho: 1.0e-4
  pseudo_inverse: damped
position: { type: sine }
orientation: { type: roll_sine }
q0: [0.0, -1.0, 1.0, 0.5, 0.0, 0.5]
duration: 5.0
