<?xml version="1.0"?>
<!-- the EMOBOT graph in lockstep with the simulator (speed max), recorded. Made by emobot_bringup.launch_file from emobot_bringup.graph; do not edit. -->
<launch>
  <arg name="seed" default="0" description="seed of every random generator of the graph"/>
  <arg name="world" default="default" description="simulator world: a name ('default', 'open_room') or a YAML path"/>
  <node pkg="emobot_bag" exec="recorder_node" name="recorder" output="screen">
    <param name="use_sim_time" value="true"/>
  </node>
  <node pkg="emobot_behaviours" exec="behaviour_node" name="behaviours" output="screen">
    <param name="use_sim_time" value="true"/>
    <param name="seed" value="$(var seed)"/>
    <param name="lockstep" value="true"/>
    <param name="stamped" value="true"/>
  </node>
  <node pkg="emobot_selector" exec="selector_node" name="selector" output="screen">
    <param name="seed" value="$(var seed)"/>
    <param name="lockstep" value="true"/>
  </node>
  <node pkg="emobot_ivs" exec="ivs_node" name="ivs" output="screen"/>
  <node pkg="emobot_sensors" exec="virtual_sensors_node" name="virtual_sensors" output="screen"/>
  <node pkg="emobot_sim" exec="sim_node" name="sim" output="screen">
    <param name="seed" value="$(var seed)"/>
    <param name="lockstep" value="true"/>
    <param name="world" value="$(var world)"/>
    <param name="speed" value="1.0"/>
    <param name="stamped" value="true"/>
    <param name="wait_for_nodes" value="recorder,behaviours,selector,ivs,virtual_sensors"/>
    <param name="max_recorder_lag" value="100"/>
  </node>
</launch>
