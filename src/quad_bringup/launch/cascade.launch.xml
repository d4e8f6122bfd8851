<!--
  The cascade launch in XML: the same arguments as cascade.launch.py, which it includes (so the
  nodes, their parameters and the heartbeat check before they start are defined once).

    ros2 launch quad_bringup cascade.launch.xml mode:=event record:=true bag:=flight1
-->
<launch>
  <arg name="mode" default="periodic" description="attitude-loop transmissions: every sample (periodic) or on events (event)"/>
  <arg name="scenario" default="demo" description="shipped scenario whose parameter file to use"/>
  <arg name="params_file" default="$(find-pkg-share quad_bringup)/config/$(var scenario)_$(var mode).yaml" description="ROS 2 parameter file for the three nodes"/>
  <arg name="namespace" default="" description="namespace of the vehicle"/>
  <arg name="use_sim_time" default="false" description="run on /clock published by the plant"/>
  <arg name="sync" default="false" description="synchronous simulated time: the plant advances when every loop finished its instant"/>
  <arg name="vehicles" default="1" description="how many cascades, under namespace/uav1.. when above 1"/>
  <arg name="spacing" default="2.0" description="metres between vehicles along x"/>
  <arg name="record" default="false" description="start the recorder too"/>
  <arg name="bag" default="" description="bag folder for record:=true (default: bag_date_time)"/>
  <arg name="lifecycle" default="false" description="managed nodes: unconfigured until a lifecycle manager configures and activates them"/>
  <arg name="reference" default="" description="outer-loop reference instead of the file's (topic: follow a planner's path or goal)"/>
  <arg name="dds_transport" default="udp" description="udp: Fast DDS on UDPv4 only (a killed node stalls no publisher); default: its own choice"/>
  <include file="$(find-pkg-share quad_bringup)/launch/cascade.launch.py">
    <arg name="mode" value="$(var mode)"/>
    <arg name="scenario" value="$(var scenario)"/>
    <arg name="params_file" value="$(var params_file)"/>
    <arg name="namespace" value="$(var namespace)"/>
    <arg name="use_sim_time" value="$(var use_sim_time)"/>
    <arg name="sync" value="$(var sync)"/>
    <arg name="vehicles" value="$(var vehicles)"/>
    <arg name="spacing" value="$(var spacing)"/>
    <arg name="record" value="$(var record)"/>
    <arg name="bag" value="$(var bag)"/>
    <arg name="lifecycle" value="$(var lifecycle)"/>
    <arg name="reference" value="$(var reference)"/>
    <arg name="dds_transport" value="$(var dds_transport)"/>
  </include>
</launch>
