<!-- lcm_bridge and the grasp-primitive action server in one process (grasp_stack_node): the
     same topics, action, service, frames and parameters as sim.launch's lcm_bridge plus
     grasp_primitive.launch, with the round trip bridge -> server -> bridge inside the process
     (no serialization, no TCP). Start grasp_sim separately (sim.launch bridge:=false).

     roslaunch robust_grasp_primitive grasp_stack.launch [config:=FILE.yaml] [lockstep:=false]
         [lockstep_period:=0.001] [wrist_timeout_s:=0.1] [lcm_url:=udpm://239.255.76.67:7667?ttl=0]
         [stale_periods:=3.0] [min_stale_timeout_s:=0.0] [clock_min_interval_s:=0.0]

     Parameters: ~lcm_bridge/... are the bridge's (docs/bridge.md), ~grasp_primitive_node/...
     the server's (config/grasp_primitive.yaml, docs/action_server.md). -->
<launch>
  <arg name="config" default="$(find robust_grasp_primitive)/config/grasp_primitive.yaml"/>
  <arg name="output" default="screen"/>
  <arg name="required" default="true"/>
  <arg name="lockstep" default="false"/>
  <arg name="wrist_timeout_s" default="0.1" doc="wall time without wrist/wrench that is a fault"/>
  <arg name="lockstep_period" default="0.001" doc="as grasp_sim's; 0.001 suits any"/>
  <arg name="lcm_url" default="udpm://239.255.76.67:7667?ttl=0"/>
  <arg name="stale_periods" default="3.0"/>
  <arg name="min_stale_timeout_s" default="0.0"/>
  <arg name="clock_min_interval_s" default="0.0" doc="sim s between /clock messages (0 = every change)"/>
  <node pkg="robust_grasp_primitive" type="grasp_stack_node" name="grasp_stack_node"
        output="$(arg output)" required="$(arg required)">
    <param name="lcm_bridge/lcm_url" value="$(arg lcm_url)"/>
    <param name="lcm_bridge/stale_periods" value="$(arg stale_periods)"/>
    <param name="lcm_bridge/min_stale_timeout_s" value="$(arg min_stale_timeout_s)"/>
    <param name="lcm_bridge/clock_min_interval_s" value="$(arg clock_min_interval_s)"/>
    <rosparam command="load" file="$(arg config)" ns="grasp_primitive_node"/>
    <param name="grasp_primitive_node/wrist_timeout_s" value="$(arg wrist_timeout_s)"/>
    <param if="$(arg lockstep)" name="grasp_primitive_node/stream_wait_periods" value="1.0"/>
    <param name="grasp_primitive_node/lockstep_period_s" value="$(arg lockstep_period)"/>
  </node>
</launch>
