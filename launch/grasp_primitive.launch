<!-- The grasp-primitive action server on /grasp_primitive (docs/action_server.md).

     roslaunch robust_grasp_primitive grasp_primitive.launch [config:=FILE.yaml] [output:=screen]
         [lockstep:=false] [lockstep_period:=0.001] [wrist_timeout_s:=0.1]

     lockstep:=true (beside grasp_sim lockstep:=true): every tick waits for the joint states and
     tactile frames stamped at or before it (stream_wait_periods 1.0), so that a trial is the
     same on the same seed whatever the order in which the topics' messages arrive.

     Parameters: config/grasp_primitive.yaml (defaults of every controller threshold); pass
     another file with config:=, or override single values with <param> in an including file.
     Expects the bridge's topics (sim.launch or a hardware driver) and use_sim_time as they set. -->
<launch>
  <arg name="config" default="$(find robust_grasp_primitive)/config/grasp_primitive.yaml"/>
  <arg name="output" default="screen"/>
  <arg name="required" default="true"/>
  <arg name="lockstep" default="false"/>
  <arg name="wrist_timeout_s" default="0.1" doc="wall time without wrist/wrench that is a fault"/>
  <arg name="lockstep_period" default="0.001" doc="as grasp_sim's; 0.001 suits any"/>
  <node pkg="robust_grasp_primitive" type="grasp_primitive_node" name="grasp_primitive_node"
        output="$(arg output)" required="$(arg required)">
    <rosparam command="load" file="$(arg config)"/>
    <param name="wrist_timeout_s" value="$(arg wrist_timeout_s)"/>
    <param if="$(arg lockstep)" name="stream_wait_periods" value="1.0"/>
    <param name="lockstep_period_s" value="$(arg lockstep_period)"/>
  </node>
</launch>
