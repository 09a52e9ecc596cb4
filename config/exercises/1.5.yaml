# Lab 3, exercise 1.5: Cartesian PD + postural task
exercise: "1.5"
title: "Cartesian PD + postural task"
controller:
  kind: cartesian_pd_postural
  gains: { kx: [1000, 1000, 1000], dx: [300, 300, 300], kq: [50], dq: [10] }
position: { type: sine }
q0: [0.0, -1.0, 1.0, 0.5, 0.0, 0.5]
duration: 5.0
