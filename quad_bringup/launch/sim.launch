<!-- Simulator machine: the physical truth (quad_sim) and the radio link between base station and
     onboard loop. Publishes /clock: every node of the suite runs on sim time. -->
<launch>
  <arg name="machine" default="localhost"/>
  <arg name="seed" default="0" doc="seeds every noise source (sensors, link)"/>
  <arg name="real_time_factor" default="1.0" doc="1 = wall clock, 0 = as fast as possible"/>
  <arg name="lockstep" default="false" doc="hold the simulator for every node that closes the loop (README, Lockstep): sets /lockstep, which those nodes read"/>
  <arg name="lockstep_participants" default="[]" doc="nodes the simulator waits for before its first step in lockstep"/>
  <arg name="initial_position" default="[0.0, 4.0, 3.0]" doc="hover start [m]"/>
  <arg name="initial_yaw" default="-2.35619" doc="[rad]"/>
  <arg name="duration" default="0" doc="stop after this sim time [s]; 0 = run until shut down"/>
  <arg name="clock_rate" default="1000.0" doc="/clock rate [Hz] (the physics rate by default)"/>
  <arg name="link_latency" default="0.010"/>
  <arg name="link_jitter" default="0.002"/>
  <arg name="link_drop_probability" default="0.01"/>
  <arg name="link" default="true" doc="start the radio link emulator"/>
  <arg name="scenario_param" default="" doc="parameter holding the scenario whose initial state the vehicle starts in (the mission loads it at /scenario); the simulator waits for it; empty = initial_position/initial_yaw"/>
  <arg name="load_vehicle" default="true" doc="load config/vehicle.yaml at /vehicle, where every node finds it (an including launch file that already did passes false)"/>
  <arg name="manager" default="" doc="a nodelet manager to load these nodes into (README, Nodelets); empty: a process each"/>
  <machine name="localhost" address="127.0.0.1" default="true"/>

  <param name="/use_sim_time" value="true"/>
  <param name="/lockstep" value="$(arg lockstep)"/>
  <rosparam if="$(arg load_vehicle)" file="$(find quad_bringup)/config/vehicle.yaml" command="load"/>

  <group ns="quad">
      <node machine="$(arg machine)" name="sim" pkg="$(eval 'nodelet' if manager else 'quad_sim_ode')" type="$(eval 'nodelet' if manager else 'quad_sim')"
          args="$(eval ('load quad_sim_ode/Sim ' + manager) if manager else '')" output="screen" required="true">
      <rosparam file="$(find quad_bringup)/config/sim.yaml" command="load"/>
      <param name="seed" value="$(arg seed)"/>
      <param name="real_time_factor" value="$(arg real_time_factor)"/>
      <param name="lockstep" value="$(arg lockstep)"/>
      <rosparam param="lockstep_participants" subst_value="true">$(arg lockstep_participants)</rosparam>
      <rosparam param="initial_position" subst_value="true">$(arg initial_position)</rosparam>
      <param name="initial_yaw" value="$(arg initial_yaw)"/>
      <param name="duration" value="$(arg duration)"/>
      <param name="clock_rate" value="$(arg clock_rate)"/>
      <param name="scenario_param" value="$(arg scenario_param)"/>
      <remap from="target/odom" to="/target/odom"/>
      <remap from="target/mocap/pose" to="/target/mocap/pose"/>
    </node>
    <node if="$(arg link)" machine="$(arg machine)" name="radio_link" pkg="$(eval 'nodelet' if manager else 'quad_sim_ode')" type="$(eval 'nodelet' if manager else 'radio_link')"
          args="$(eval ('load quad_sim_ode/RadioLink ' + manager) if manager else '')" output="screen">
      <param name="seed" value="$(arg seed)"/>
      <param name="latency" value="$(arg link_latency)"/>
      <param name="jitter" value="$(arg link_jitter)"/>
      <param name="drop_probability" value="$(arg link_drop_probability)"/>
    </node>
  </group>
</launch>
