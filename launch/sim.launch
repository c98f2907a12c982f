<!-- The simulated hand as ROS sees it: grasp_sim (LCM only) + lcm_bridge + robot_state_publisher.

     roslaunch robust_grasp_primitive sim.launch [object:=box2] [rate:=realtime|max|FACTOR]
         [lockstep:=false] [lockstep_period:=0.005] [lcm_url:=udpm://239.255.76.67:7667?ttl=0]
         [use_sim_time:=true] [links_tf:=true] [bridge:=true]

     /clock comes from the bridge (sim time), so every node started with use_sim_time true
     follows the simulator, also at rate:=max or a FACTOR. Staleness (/diagnostics,
     /hand/sensors_ok) is judged in wall time: at a FACTOR below 1 raise min_stale_timeout_s. -->
<launch>
  <arg name="object" default="box2"/>
  <arg name="rate" default="realtime"/>
  <arg name="lockstep" default="false"/>
  <arg name="lockstep_period" default="0.005" doc="sim s between lockstep waits (0.001 = every step)"/>
  <arg name="lcm_url" default="udpm://239.255.76.67:7667?ttl=0"/>
  <arg name="use_sim_time" default="true"/>
  <arg name="sim_args" default="" doc="extra grasp_sim options, e.g. '--seed 3 --no-noise'"/>
  <arg name="stale_periods" default="3.0"/>
  <arg name="min_stale_timeout_s" default="0.0"/>
  <arg name="clock_min_interval_s" default="0.0" doc="sim s between /clock messages (0 = every change)"/>
  <arg name="bridge" default="true"
       doc="false: no lcm_bridge here (grasp_stack.launch runs it in one process with the server)"/>
  <arg name="links_tf" default="true"
       doc="robot_state_publisher: tf of the finger links, for RViz (false in fast headless runs: it asks the master for tf_prefix at every publish)"/>

  <param name="use_sim_time" value="$(arg use_sim_time)"/>
  <param name="robot_description" textfile="$(find robust_grasp_primitive)/urdf/hand.urdf"/>

  <node if="$(arg lockstep)" pkg="robust_grasp_primitive" type="grasp_sim" name="grasp_sim"
        required="true" output="screen"
        args="--object $(arg object) --rate $(arg rate) --lcm-url '$(arg lcm_url)' --lockstep --lockstep-period $(arg lockstep_period) $(arg sim_args)"/>
  <node unless="$(arg lockstep)" pkg="robust_grasp_primitive" type="grasp_sim" name="grasp_sim"
        required="true" output="screen"
        args="--object $(arg object) --rate $(arg rate) --lcm-url '$(arg lcm_url)' $(arg sim_args)"/>

  <node if="$(arg bridge)" pkg="robust_grasp_primitive" type="lcm_bridge" name="lcm_bridge" required="true"
        output="screen">
    <param name="lcm_url" value="$(arg lcm_url)"/>
    <param name="stale_periods" value="$(arg stale_periods)"/>
    <param name="min_stale_timeout_s" value="$(arg min_stale_timeout_s)"/>
    <param name="clock_min_interval_s" value="$(arg clock_min_interval_s)"/>
  </node>

  <node if="$(arg links_tf)" pkg="robot_state_publisher" type="robot_state_publisher"
        name="robot_state_publisher">
    <remap from="joint_states" to="hand/joint_states"/>
  </node>
</launch>
