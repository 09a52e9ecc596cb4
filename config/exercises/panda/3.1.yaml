# Lab 3, exercise 3.1 on the Franka Emika Panda (7 joints; the URDF's two
# finger joints locked closed. From example-robot-data: `export EXAMPLE_ROBOT_DATA=$(scripts/install_robot_data.sh)`).
# PD on position and orientation (angle-axis) + g. The lab's Do = 30 is
# beyond what the step holds about the hand's own axis (reflected inertia
# about 0.0066 kg·m² at q0: largest stable Do about 12 at dt = 1 ms), so
# Do = 5, near critical damping with Ko = 800 there.
exercise: "panda-3.1"
title: "Panda: PD on position + orientation (angle-axis)"
urdf: "${EXAMPLE_ROBOT_DATA}/robots/panda_description/urdf/panda.urdf"
frame: panda_hand_tcp
lock_joints: [panda_finger_joint1, panda_finger_joint2]
controller:
  kind: pd_6d
  gains: { kx: [1000, 1000, 1000], dx: [300, 300, 300], ko: [800, 800, 800], do: [5, 5, 5] }
position: { type: sine }
orientation: { type: fixed_rotation, rotation: [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]] }
q0: [0.0, -0.785398, 0.0, -2.356194, 0.0, 1.570796, 0.785398]
duration: 5.0
