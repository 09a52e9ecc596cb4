# Beyond the lab, exercise 2.5: slide along a table under a normal force (MuJoCo)
exercise: "2.5"
title: "Slide along a table under a normal force: friction against mu F_n (MuJoCo)"
controller:
  kind: cartesian_pd_gravity
  gains: { kx: [1000, 1000, 1000], dx: [300, 300, 300], kq: [50], dq: [10] }
# x: 8 cm back and forth at 0.25 Hz; z: from the start 10 cm below where the
# tool started (a sine of frequency 0 and phase -pi/2 is the constant -A),
# 5.6 cm below the surface the tool slides on.
position:
  type: sine
  amplitude: [0.08, 0.0, 0.1]
  frequency: [0.25, 0.0, 0.0]
  phase: [0.0, 0.0, -1.5707963267948966]
  stop_time: .inf
q0: [0.0, -1.0, 1.0, 0.5, 0.0, 0.5]
duration: 6.0
sim: { engine: mujoco }
scene:
  tool_radius: 0.02
  boxes:
    - { name: table, pos: [0.58, 0.19, 0.28], size: [0.6, 0.4, 0.04], friction: 0.3 }
