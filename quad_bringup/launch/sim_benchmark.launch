<!-- Simulator benchmark: the node in lockstep, as fast as possible, with a trivial hover responder in
     another process; quad_sim prints the real-time factor when it stops. -->
<launch>
  <arg name="duration" default="20.0"/>
  <arg name="clock_rate" default="1000.0"/>
  <include file="$(find quad_bringup)/launch/sim.launch">
    <arg name="lockstep" value="true"/>
    <arg name="real_time_factor" value="0"/>
    <arg name="duration" value="$(arg duration)"/>
    <arg name="link" value="false"/>
    <arg name="clock_rate" value="$(arg clock_rate)"/>
  </include>
  <arg name="responder_sim_time" default="false" doc="the trivial responder needs no clock; true makes it a /clock subscriber as well"/>
  <node ns="quad" name="hover_responder" pkg="quad_sim_ode" type="hover_responder">
    <remap unless="$(arg responder_sim_time)" from="/use_sim_time" to="/quad/hover_responder/no_sim_time"/>
  </node>
</launch>
