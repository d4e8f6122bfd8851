<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>quad_runner</name>
  <version>0.1.0</version>
  <description>The graph runner of quad-cascade: starts the nodes as processes on their own ROS domain, monitors and reports a flight (quad fly, quad demo), fleets, and the parameter tables read from running nodes (quad describe).</description>
  <maintainer email="dev@quad-cascade.local">quad-cascade maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>quad_attitude_ctl</exec_depend>
  <exec_depend>quad_bag</exec_depend>
  <exec_depend>quad_cascade</exec_depend>
  <exec_depend>quad_core</exec_depend>
  <exec_depend>quad_lab</exec_depend>
  <exec_depend>quad_msgs_util</exec_depend>
  <exec_depend>quad_node_framework</exec_depend>
  <exec_depend>quad_position_ctl</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>lifecycle_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
