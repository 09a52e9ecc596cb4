#!/usr/bin/python3
"""Run joint_state_publisher_gui so that it works on Debian 12.

Debian 12's joint_state_publisher_gui (1.15.1) passes floats to
QSlider.setValue, which PyQt5 refuses on Python 3.10 and later ("setValue(self,
a0: int): argument 1 has unexpected type 'float'"), so it dies at start. This
wrapper makes QSlider.setValue round its argument, then runs the installed
script unchanged, with the same command-line arguments. visualize.launch uses
it for test_joints:=true.
"""
import runpy
import sys

import roslib.packages
from python_qt_binding.QtWidgets import QSlider

_set_value = QSlider.setValue


def _set_value_rounded(self, value):
    _set_value(self, int(round(value)))


QSlider.setValue = _set_value_rounded

matches = roslib.packages.find_node("joint_state_publisher_gui", "joint_state_publisher_gui")
if not matches:
    sys.exit("jsp_gui_compat.py: joint_state_publisher_gui is not installed")
sys.argv[0] = matches[0]
runpy.run_path(matches[0], run_name="__main__")
