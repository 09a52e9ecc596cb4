# Beyond the lab, exercise 2.4: press on a table (MuJoCo)
exercise: "2.4"
title: "Press on a table: Cartesian impedance with the reference below the surface (MuJoCo)"
controller:
  kind: cartesian_pd_gravity
  gains: { kx: [1000, 1000, 1000], dx: [300, 300, 300], kq: [50], dq: [10] }
# The tool starts 4.4 cm above the table; from 0.2 s on the reference is
# 10 cm below where it started, 5.6 cm below the surface the tool rests on.
position: { type: step, offset: [0.0, 0.0, -0.1], time: 0.2 }
q0: [0.0, -1.0, 1.0, 0.5, 0.0, 0.5]
duration: 3.0
sim: { engine: mujoco }
scene:
  tool_radius: 0.02
  boxes:
    - { name: table, pos: [0.58, 0.19, 0.28], size: [0.4, 0.4, 0.04], friction: 0.5 }
