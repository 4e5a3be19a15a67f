"""The core never imports rclpy: it is testable and usable without ROS."""
import re
import subprocess
import sys
from pathlib import Path

CORE = Path(__file__).resolve().parent.parent / 'pm_joint_ros' / 'core'


def test_no_core_module_imports_ros():
    ros_import = re.compile(r'^\s*(import|from)\s+(rclpy|\w+_msgs|\w+_srvs)\b', re.M)
    for path in CORE.glob('*.py'):
        assert not ros_import.search(path.read_text()), path


def test_importing_the_core_and_the_study_loads_no_ros_module():
    code = ('import sys, pm_joint_ros.core.simulation, pm_joint_ros.core.parameters, '
            'pm_joint_ros.study; print(sorted(m for m in sys.modules if "rclpy" in m or '
            'm.endswith("_msgs")))')
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == '[]'
