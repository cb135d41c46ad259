<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>crane_sim</name>
  <version>0.1.0</version>
  <description>Crane plant models (pure numpy), drives, friction, hook IMU and encoders, and the sim node.</description>
  <maintainer email="maintainers@crane-antisway.org">Crane anti-sway maintainers</maintainer>
  <license>Apache-2.0</license>
  <exec_depend>crane_description</exec_depend>
  <exec_depend>crane_msgs</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-sympy</exec_depend>
  <!-- optional: a C compiler (cc) for the compiled backend; without one the numpy path runs -->
  <test_depend>python3-cranebench</test_depend>  <!-- optional comparison plant (test skipped without it) -->
  <test_depend>python3-pytest</test_depend>
  <test_depend>rcl_interfaces</test_depend>
  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
