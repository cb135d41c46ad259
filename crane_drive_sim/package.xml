<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>crane_drive_sim</name>
  <version>0.1.0</version>
  <description>Simulated crane PLC for crane_drive: crane_sim's plant stepped in real time behind a Modbus TCP server (vfd_sim).</description>
  <maintainer email="maintainers@crane-antisway.org">Crane anti-sway maintainers</maintainer>
  <license>Apache-2.0</license>
  <exec_depend>crane_drive</exec_depend>
  <exec_depend>crane_sim</exec_depend>
  <exec_depend>crane_description</exec_depend>
  <exec_depend>crane_msgs</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-pymodbus</test_depend>
  <test_depend>crane_testing</test_depend>
  <test_depend>python3-numpy</test_depend>
  <test_depend>sensor_msgs</test_depend>
  <test_depend>lifecycle_msgs</test_depend>
  <test_depend>std_srvs</test_depend>
  <test_depend>crane_controller</test_depend>
  <test_depend>crane_estimator</test_depend>
  <test_depend>crane_planner</test_depend>
  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
