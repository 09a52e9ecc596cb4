# Lab 3, exercise 3.6 on the Franka Emika Panda (7 joints; the URDF's two
# finger joints locked closed. From example-robot-data: `export EXAMPLE_ROBOT_DATA=$(scripts/install_robot_data.sh)`).
# Full 6D task-space inverse dynamics with the lab's gains, the roll sine
# about the hand's start orientation. A 6D task leaves the Panda one joint
# of self-motion, which the lab's law does not control: id_6d adds the
# postural task and the rest of h in the dynamically consistent null space
# (see src/control/id_6d.rs), Kq and Dq as in panda/2.1.
exercise: "panda-3.6"
title: "Panda: full 6D task-space inverse dynamics + postural task"
urdf: "${EXAMPLE_ROBOT_DATA}/robots/panda_description/urdf/panda.urdf"
frame: panda_hand_tcp
lock_joints: [panda_finger_joint1, panda_finger_joint2]
controller:
  kind: id_6d
  gains: { kx: [1000, 1000, 1000], dx: [300, 300, 300], ko: [800, 800, 800], do: [30, 30, 30], kq: [50], dq: [10] }
  rho: 1.0e-4
  pseudo_inverse: damped
  null_space: dynamically_consistent
position: { type: sine }
orientation: { type: roll_sine }
q0: [0.0, -0.785398, 0.0, -2.356194, 0.0, 1.570796, 0.785398]
duration: 5.0
