<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>quad_core</name>
  <version>0.1.0</version>
  <description>ROS-free numpy core of quad-cascade: rotations, state types, parameter schemas, metrics, vehicles and reusable control blocks.</description>
  <maintainer email="dev@quad-cascade.local">quad-cascade maintainers</maintainer>
  <license>Apache-2.0</license>

  <!-- optional at run time: without it the kernels of quad_core.compiled run as Python -->

  <exec_depend>python3-numba</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
