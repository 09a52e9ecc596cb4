# Lab 3, exercise 2.2: Cartesian space inverse dynamics, simplified
exercise: "2.2"
title: "Cartesian space inverse dynamics, simplified"
controller:
  kind: cartesian_id_simplified
  gains: { kx: [1000, 1000, 1000], dx: [300, 300, 300], kq: [50], dq: [10] }
position: { type: sine }
q0: [0.0, -1.0, 1.0, 0.5, 0.0, 0.5]
duration: 5.0
