# Beyond the lab, exercise 3.7: touch a wall with the orientation held (MuJoCo)
exercise: "3.7"
title: "Touch a wall with the orientation held: 6D PD, the reference behind the wall (MuJoCo)"
controller:
  kind: pd_6d
  gains: { kx: [1000, 1000, 1000], dx: [300, 300, 300], ko: [800, 800, 800], do: [30, 30, 30] }
# The tool starts 4 cm in front of the wall; from 0.2 s on the reference is
# 10 cm further on, 6 cm behind the wall's face. The orientation: held. q0
# is locosim's (wrist_2 at 0.4 rad): at the lab's (wrist_2 at 0) the 6D
# Jacobian is singular.
position: { type: step, offset: [0.1, 0.0, 0.0], time: 0.2 }
q0: [0.0, -1.0, 1.0, 0.5, 0.4, 0.5]
duration: 3.0
sim: { engine: mujoco }
scene:
  tool_radius: 0.02
  boxes:
    - { name: wall, pos: [0.6846, 0.185, 0.35], size: [0.04, 0.6, 0.6], friction: 0.5 }
