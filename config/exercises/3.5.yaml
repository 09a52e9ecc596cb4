# Lab 3, exercise 3.5: PD position + orientation (quaternion error)
exercise: "3.5"
title: "PD position + orientation (quaternion error)"
controller:
  kind: pd_6d_quaternion
  gains: { kx: [1000, 1000, 1000], dx: [300, 300, 300], ko: [800, 800, 800], do: [30, 30, 30] }
position: { type: sine }
orientation: { type: fixed_rotation, rotation: [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]] }
q0: [0.0, -1.0, 1.0, 0.5, 0.0, 0.5]
duration: 5.0
