# Lab 3, exercise 2.1 on the Franka Emika Panda (7 joints; the URDF's two
# finger joints locked closed. From example-robot-data: `export EXAMPLE_ROBOT_DATA=$(scripts/install_robot_data.sh)`).
# Cartesian inverse dynamics on panda_hand_tcp, the lab's gains, the
# postural task through the dynamically consistent null space (through
# the lab's projector the 4-dimensional self-motion of the arm pulls the
# hand about 1 cm off the sine in x).
exercise: "panda-2.1"
title: "Panda: Cartesian space inverse dynamics"
urdf: "${EXAMPLE_ROBOT_DATA}/robots/panda_description/urdf/panda.urdf"
frame: panda_hand_tcp
lock_joints: [panda_finger_joint1, panda_finger_joint2]
controller:
  kind: cartesian_id
  gains: { kx: [1000, 1000, 1000], dx: [300, 300, 300], kq: [50], dq: [10] }
  null_space: dynamically_consistent
position: { type: sine }
q0: [0.0, -0.785398, 0.0, -2.356194, 0.0, 1.570796, 0.785398]
duration: 5.0
