# Lab 3, exercise 2.3: External force on the linearized arm
exercise: "2.3"
title: "External force on the linearized arm"
controller:
  kind: cartesian_id_simplified
  gains: { kx: [1000, 1000, 1000], dx: [300, 300, 300], kq: [50], dq: [10] }
position: { type: constant }
q0: [0.0, -1.0, 1.0, 0.5, 0.0, 0.5]
duration: 5.0
sim: { ext_force: [0.0, 0.0, 200.0], ext_force_start: 1.0 }
