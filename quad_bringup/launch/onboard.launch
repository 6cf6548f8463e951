<!-- Onboard machine: the attitude loop (IMU -> rotor forces). -->
<launch>
  <arg name="machine" default="localhost"/>
  <arg name="load_vehicle" default="true" doc="load config/vehicle.yaml at /vehicle, where every node finds it (an including launch file that already did passes false)"/>
  <arg name="manager" default="" doc="a nodelet manager to load these nodes into (README, Nodelets); empty: a process each"/>
  <machine name="localhost" address="127.0.0.1" default="true"/>
  <param name="/use_sim_time" value="true"/>
  <rosparam if="$(arg load_vehicle)" file="$(find quad_bringup)/config/vehicle.yaml" command="load"/>
  <group ns="quad">
    <node machine="$(arg machine)" name="onboard_attitude" pkg="$(eval 'nodelet' if manager else 'quad_se3_controller')" type="$(eval 'nodelet' if manager else 'onboard_attitude')"
          args="$(eval ('load quad_se3_controller/OnboardAttitude ' + manager) if manager else '')"
          output="screen" required="true">
      <rosparam file="$(find quad_bringup)/config/controller.yaml" command="load"/>
    </node>
  </group>
</launch>
