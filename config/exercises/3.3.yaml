# Lab 3, exercise 3.3: PD position + orientation, sinusoidal roll reference
exercise: "3.3"
title: "PD position + orientation, sinusoidal roll reference"
controller:
  kind: pd_6d
  gains: { kx: [1000, 1000, 1000], dx: [300, 300, 300], ko: [800, 800, 800], do: [30, 30, 30] }
position: { type: sine }
orientation: { type: roll_sine }
q0: [0.0, -1.0, 1.0, 0.5, 0.0, 0.5]
duration: 5.0
