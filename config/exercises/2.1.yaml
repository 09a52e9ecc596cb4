# Lab 3, exercise 2.1: Cartesian space inverse dynamics
exercise: "2.1"
title: "Cartesian space inverse dynamics"
controller:
  kind: cartesian_id
  gains: { kx: [1000, 1000, 1000], dx: [300, 300, 300], kq: [50], dq: [10] }
position: { type: sine }
q0: [0.0, -1.0, 1.0, 0.5, 0.0, 0.5]
duration: 5.0
