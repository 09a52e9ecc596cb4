# Lab 3, exercise 3.4: PD position + orientation, roll unwrapping
exercise: "3.4"
title: "PD position + orientation, roll unwrapping"
controller:
  kind: pd_6d
  gains: { kx: [1000, 1000, 1000], dx: [300, 300, 300], ko: [800, 800, 800], do: [30, 30, 30] }
position: { type: sine }
orientation: { type: roll_sine }
q0: [0.0, -1.0, 1.0, 0.5, 0.0, 0.5]
duration: 5.0
