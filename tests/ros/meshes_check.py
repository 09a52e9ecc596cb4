#!/usr/bin/python3
"""rostest node: the mesh and the primitive UR5 descriptions, and which one
the launch files load.

* /robot_description (meshes.test loads it with meshes:=true) is
  urdf/ur5_meshes.urdf, and each package:// mesh in it is an installed file.
* `roslaunch --dump-params` of launch/ur5.launch and launch/visualize.launch
  (no nodes started): robot_description is urdf/ur5_meshes.urdf with
  meshes:=true or TSC_MESHES=true, urdf/ur5.urdf with meshes:=false,
  TSC_MESHES=false or TSC_MESHES unset; meshes:=true with
  example_robot_descriptions off ROS_PACKAGE_PATH fails, naming it.
"""
import os
import re
import subprocess
import unittest

import rospkg
import rospy
import rostest
import yaml

PKG = "task_space_control"
LAUNCHES = ["ur5.launch", "visualize.launch"]


def package_path():
    return rospkg.RosPack().get_path(PKG)


def urdf_text(name):
    with open(os.path.join(package_path(), "urdf", name)) as f:
        return f.read()


def dump_params(launch, args=(), env_changes=None):
    """(robot_description, output) of `roslaunch --dump-params LAUNCH
    ARGS...` with TSC_MESHES unset unless env_changes sets it; (None,
    output) when the launch file does not load."""
    env = dict(os.environ)
    env.pop("TSC_MESHES", None)
    env.update(env_changes or {})
    env = {k: v for k, v in env.items() if v is not None}
    p = subprocess.run(
        ["roslaunch", "--dump-params", os.path.join(package_path(), "launch", launch)] + list(args),
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        universal_newlines=True,
        timeout=60,
    )
    # roslaunch --dump-params exits with 0 even when the launch file does
    # not load: a failure is output that is not the parameters.
    try:
        params = yaml.safe_load(p.stdout)
    except yaml.YAMLError:
        params = None
    if p.returncode != 0 or not isinstance(params, dict):
        return None, p.stdout
    return params.get("/robot_description"), p.stdout


class MeshesTest(unittest.TestCase):
    def test_the_loaded_description_has_the_meshes_and_they_resolve(self):
        description = rospy.get_param("/robot_description")
        self.assertEqual(description, urdf_text("ur5_meshes.urdf"))
        meshes = re.findall(r'filename="package://([^/"]+)/([^"]+)"', description)
        self.assertEqual(len(meshes), 7, meshes)
        rp = rospkg.RosPack()
        for pkg, rel in meshes:
            self.assertEqual(pkg, "example_robot_descriptions")
            path = os.path.join(rp.get_path(pkg), rel)
            self.assertTrue(os.path.isfile(path), "package://%s/%s: %s is not a file" % (pkg, rel, path))
            self.assertTrue(rel.endswith(".dae"), rel)

    def test_the_launch_files_pick_the_description_by_arg_and_by_TSC_MESHES(self):
        meshes, primitives = urdf_text("ur5_meshes.urdf"), urdf_text("ur5.urdf")
        self.assertNotIn("package://", primitives)
        cases = [
            ("meshes:=true", ["meshes:=true"], {}, meshes),
            ("meshes:=false", ["meshes:=false"], {}, primitives),
            ("TSC_MESHES=true", [], {"TSC_MESHES": "true"}, meshes),
            ("TSC_MESHES=false", [], {"TSC_MESHES": "false"}, primitives),
            ("TSC_MESHES unset", [], {}, primitives),
            ("TSC_MESHES=true, meshes:=false", ["meshes:=false"], {"TSC_MESHES": "true"}, primitives),
        ]
        for launch in LAUNCHES:
            for what, args, env, want in cases:
                got, out = dump_params(launch, args, env)
                self.assertIsNotNone(got, "%s %s failed:\n%s" % (launch, what, out))
                self.assertEqual(got, want, "%s with %s loads the wrong description" % (launch, what))

    def test_meshes_without_example_robot_descriptions_stop_the_launch_naming_it(self):
        # ROS_PACKAGE_PATH without the robot data's share folder.
        kept = [p for p in os.environ.get("ROS_PACKAGE_PATH", "").split(":") if p and not os.path.isdir(os.path.join(p, "example-robot-data"))]
        self.assertIn(package_path(), [os.path.realpath(p) for p in kept] + kept)
        for launch in LAUNCHES:
            got, out = dump_params(launch, ["meshes:=true"], {"ROS_PACKAGE_PATH": ":".join(kept)})
            self.assertIsNone(got, "%s meshes:=true without the package should fail" % launch)
            self.assertIn("example_robot_descriptions", out)
            # The primitives need nothing more.
            got, out = dump_params(launch, ["meshes:=false"], {"ROS_PACKAGE_PATH": ":".join(kept)})
            self.assertEqual(got, urdf_text("ur5.urdf"), out)


if __name__ == "__main__":
    rospy.init_node("meshes_check", anonymous=True)
    rostest.rosrun(PKG, "meshes", MeshesTest)
