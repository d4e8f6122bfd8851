<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>quad_lab</name>
  <version>0.1.0</version>
  <description>ROS-free experiment platform of quad-cascade: scenarios, the lockstep simulator, Monte Carlo, sweeps and tuning, reproduction of the papers, the parameter-file writer and the quad command line.</description>
  <maintainer email="dev@quad-cascade.local">quad-cascade maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>quad_attitude_ctl</exec_depend>
  <exec_depend>quad_core</exec_depend>
  <exec_depend>quad_plant</exec_depend>
  <exec_depend>quad_position_ctl</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
