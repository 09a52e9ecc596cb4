# Lab 3, exercise 3.2-random: PD position + orientation, a regular Euler set-point
exercise: "3.2-random"
title: "PD position + orientation, a regular Euler set-point"
controller:
  kind: pd_6d
  gains: { kx: [1000, 1000, 1000], dx: [300, 300, 300], ko: [800, 800, 800], do: [30, 30, 30] }
position: { type: sine }
orientation: { type: euler_setpoint, rpy: [0.2, 0.4, 0.8] }
q0: [0.0, -1.0, 1.0, 0.5, 0.0, 0.5]
duration: 5.0
