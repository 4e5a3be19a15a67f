<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>pm_joint_ros</name>
  <version>0.1.0</version>
  <description>
    Software-in-the-loop simulation of a pneumatic-muscle joint with an unknown nonsymmetric
    actuator dead-zone, under the adaptive neural-network control law of Tian, Zhang, Zhou and
    Chen: plant-simulator and controller nodes, an entry script, an offline study.
  </description>
  <maintainer email="pm-joint-ros@example.org">pm_joint_ros developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-threadpoolctl</exec_depend>
  <!-- the sweep's backend (requirements.txt pins dask and distributed); Debian's packages of
       these names exist, the rosdep keys are taken to follow them (not checked against
       rosdistro's python.yaml here) -->
  <exec_depend>python3-dask</exec_depend>
  <exec_depend>python3-distributed</exec_depend>
  <!-- tune: optuna and cmaes have no rosdep key and come from PyPI, pinned in requirements.txt -->
  <!-- rosbags (record, plot) and, for the tests, mcap and mcap-ros2-support have no rosdep
       key: they come from PyPI, pinned in requirements*.txt (README, "Building with colcon"). -->

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
