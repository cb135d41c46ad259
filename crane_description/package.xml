<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>crane_description</name>
  <version>0.1.0</version>
  <description>Crane parameter sets (one YAML per crane, each citing its source paper) and a typed, validated loader.</description>
  <maintainer email="maintainers@crane-antisway.org">Crane anti-sway maintainers</maintainer>
  <license>Apache-2.0</license>
  <exec_depend>python3-yaml</exec_depend>
  <!-- ros_params.py only (the rclpy glue of the parameter tables); the rest is ROS-free -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <!-- optional: the share directory of an installed package (loader.py falls back to the source tree) -->
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <test_depend>python3-pytest</test_depend>
  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
