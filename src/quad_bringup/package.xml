<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>quad_bringup</name>
  <version>0.1.0</version>
  <description>Launch files and parameter files of quad-cascade (no Python package).</description>
  <maintainer email="dev@quad-cascade.local">quad-cascade maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>quad_cascade</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>launch_xml</exec_depend>
  <!-- started by the launch files, not imported -->
  <exec_depend>quad_plant</exec_depend>
  <exec_depend>quad_position_ctl</exec_depend>
  <exec_depend>quad_attitude_ctl</exec_depend>
  <exec_depend>quad_bag</exec_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
