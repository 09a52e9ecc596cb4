# Lab 3, exercise 1.3: Inverse kinematics to joint references, joint PD + feed-forward
exercise: "1.3"
title: "Inverse kinematics to joint references, joint PD + feed-forward"
controller:
  kind: ik_joint_pd
position: { type: sine }
q0: [0.0, -1.0, 1.0, 0.5, 0.0, 0.5]
duration: 5.0
