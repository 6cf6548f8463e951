<!-- The whole pipeline on one machine, headless: simulator + radio link, planner + base station,
     onboard loop, and the mission that flies the scenario, records the bag and exits (ending the
     launch). Run base_station.launch / onboard.launch / sim.launch on separate hosts to split it. -->
<launch>
  <arg name="scenario" default="default" doc="name in quad_bringup/scenarios/ or a YAML path"/>
  <arg name="bag" default="$(optenv ROS_HOME /tmp)/grasp_demo.bag" doc="bag the mission records"/>
  <arg name="rviz" default="false"/>
  <arg name="seed" default="0"/>
  <arg name="real_time_factor" default="1.0"/>
  <arg name="lockstep" default="false"/>
  <arg name="planning_time_budget" default="1.0"/>
  <arg name="link_drop_probability" default="0.01"/>
  <arg name="mission_required" default="true" doc="the launch ends when the mission does"/>
  <arg name="scenario_file" value="$(eval arg('scenario') if arg('scenario').endswith('.yaml') else find('quad_bringup') + '/scenarios/' + arg('scenario') + '.yaml')"/>

  <param name="/use_sim_time" value="true"/>
  <rosparam file="$(arg scenario_file)" command="load" ns="scenario"/>

  <include file="$(find quad_bringup)/launch/sim.launch">
    <arg name="seed" value="$(arg seed)"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="lockstep" value="$(arg lockstep)"/>
    <arg name="link_drop_probability" value="$(arg link_drop_probability)"/>
  </include>
  <param name="/quad/sim/scenario_param" value="/scenario"/>
  <include file="$(find quad_bringup)/launch/base_station.launch">
    <arg name="planning_time_budget" value="$(arg planning_time_budget)"/>
  </include>
  <include file="$(find quad_bringup)/launch/onboard.launch"/>

  <node name="mission" pkg="quad_bringup" type="mission" output="screen" required="$(arg mission_required)">
    <param name="scenario_file" value="$(arg scenario_file)"/>
    <param name="bag" value="$(arg bag)"/>
  </node>

  <node if="$(arg rviz)" name="rviz" pkg="rviz" type="rviz" args="-d $(find quad_bringup)/config/grasp.rviz"/>
</launch>
