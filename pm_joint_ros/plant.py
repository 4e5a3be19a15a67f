"""``python -m pm_joint_ros.plant``: the plant-simulator node (``pm_joint_ros.ros.plant``)."""
import sys

from .ros.plant import main

if __name__ == '__main__':
    sys.exit(main())
