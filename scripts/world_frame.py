#!/usr/bin/python3
"""Publishes the identity transform world -> ~child (default panda_link0)
on /tf_static (latched), for an arm whose URDF has no `world` link: the
nodes draw their markers in frame `world`, and the model's world is the
URDF's root link. Used by launch/panda.launch."""
import rospy
from geometry_msgs.msg import TransformStamped
from tf2_msgs.msg import TFMessage

if __name__ == "__main__":
    rospy.init_node("world_frame")
    t = TransformStamped()
    t.header.frame_id = "world"
    t.child_frame_id = str(rospy.get_param("~child", "panda_link0"))
    t.transform.rotation.w = 1.0
    pub = rospy.Publisher("/tf_static", TFMessage, queue_size=1, latch=True)
    pub.publish(TFMessage([t]))
    rospy.spin()
