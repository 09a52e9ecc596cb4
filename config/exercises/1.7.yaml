# Lab 3, exercise 1.7: Cartesian PD + gravity compensation + feed-forward
exercise: "1.7"
title: "Cartesian PD + gravity compensation + feed-forward"
controller:
  kind: cartesian_pd_feedforward
  gains: { kx: [1000, 1000, 1000], dx: [300, 300, 300], kq: [50], dq: [10] }
position: { type: sine }
q0: [0.0, -1.0, 1.0, 0.5, 0.0, 0.5]
duration: 5.0
