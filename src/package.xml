<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>sbot_core</name>
  <version>0.1.0</version>
  <description>ROS-free core of the s-bot chain-formation stack: the controller, the simulated world and its sensors, scoring, bags and experiments; Python with three C extensions.</description>
  <maintainer email="swarm@example.org">Swarm chain-formation team</maintainer>
  <license>Apache-2.0</license>

  <!-- Python.h for the C extensions (and pybullet's build where pip has no wheel) -->
  <build_depend>python3-dev</build_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-pybullet-pip</exec_depend>
  <exec_depend>python3-rosbags-pip</exec_depend>
  <exec_depend>python3-mcap-pip</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
