"""``python -m pm_joint_ros.record``: the recorder node (``pm_joint_ros.ros.recorder``)."""
import sys

from .ros.recorder import main

if __name__ == '__main__':
    sys.exit(main())
