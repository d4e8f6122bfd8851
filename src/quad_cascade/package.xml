<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>quad_cascade</name>
  <version>0.1.0</version>
  <description>The cascade's composition: the one list of its nodes, the checks a launch runs before they start and the one-process vehicle.</description>
  <maintainer email="dev@quad-cascade.local">quad-cascade maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>quad_core</exec_depend>
  <exec_depend>quad_lab</exec_depend>
  <exec_depend>quad_msgs_util</exec_depend>
  <exec_depend>quad_node_framework</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>lifecycle_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <!-- started, not imported: the packages whose nodes nodes.py lists -->
  <exec_depend>quad_plant</exec_depend>
  <exec_depend>quad_position_ctl</exec_depend>
  <exec_depend>quad_attitude_ctl</exec_depend>
  <exec_depend>quad_bag</exec_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
