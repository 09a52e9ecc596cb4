# Lab 3, exercise 1.5 on the Franka Emika Panda (7 joints; the URDF's two
# finger joints locked closed. From example-robot-data: `export EXAMPLE_ROBOT_DATA=$(scripts/install_robot_data.sh)`).
# Cartesian PD + postural task, no gravity compensation: with one redundant
# joint the postural task has a one-dimensional null space of its own
# (the elbow's self-motion) besides the three the 3D task leaves free.
exercise: "panda-1.5"
title: "Panda: Cartesian PD + postural task"
urdf: "${EXAMPLE_ROBOT_DATA}/robots/panda_description/urdf/panda.urdf"
frame: panda_hand_tcp
lock_joints: [panda_finger_joint1, panda_finger_joint2]
controller:
  kind: cartesian_pd_postural
  gains: { kx: [1000, 1000, 1000], dx: [300, 300, 300], kq: [50], dq: [5] }
position: { type: sine }
q0: [0.0, -0.785398, 0.0, -2.356194, 0.0, 1.570796, 0.785398]
duration: 5.0
