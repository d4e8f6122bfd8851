<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>quad_bag</name>
  <version>0.1.0</version>
  <description>rosbag2-compatible MCAP bags for quad-cascade: the bag library, flight reports from bags, the recorder and player nodes, replay of a bag through the inner loop, the quad bag and quad replay commands.</description>
  <maintainer email="dev@quad-cascade.local">quad-cascade maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>quad_attitude_ctl</exec_depend>
  <exec_depend>quad_core</exec_depend>
  <exec_depend>quad_lab</exec_depend>
  <exec_depend>quad_msgs_util</exec_depend>
  <exec_depend>quad_node_framework</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>mcap-ros2-support</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
