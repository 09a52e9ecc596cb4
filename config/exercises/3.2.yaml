# Lab 3, exercise 3.2: PD position + orientation, Euler set-point at the singularity
exercise: "3.2"
title: "PD position + orientation, Euler set-point at the singularity"
controller:
  kind: pd_6d
  gains: { kx: [1000, 1000, 1000], dx: [300, 300, 300], ko: [800, 800, 800], do: [30, 30, 30] }
position: { type: sine }
orientation: { type: euler_setpoint, rpy: [0.8, 1.5707963267948966, 0.0] }
q0: [0.0, -1.0, 1.0, 0.5, 0.0, 0.5]
duration: 5.0
