"""``python -m pm_joint_ros.controller``: the controller node (``pm_joint_ros.ros.controller``)."""
import sys

from .ros.controller import main

if __name__ == '__main__':
    sys.exit(main())
