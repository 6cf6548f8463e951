<!-- Onboard machine: the attitude loop (IMU -> rotor forces). -->
<launch>
  <arg name="machine" default="localhost"/>
  <machine name="localhost" address="127.0.0.1" default="true"/>
  <param name="/use_sim_time" value="true"/>
  <group ns="quad">
    <rosparam file="$(find quad_bringup)/config/vehicle.yaml" command="load"/>
    <node machine="$(arg machine)" name="onboard_attitude" pkg="quad_se3_controller" type="onboard_attitude"
          output="screen" required="true">
      <rosparam file="$(find quad_bringup)/config/controller.yaml" command="load"/>
    </node>
  </group>
</launch>
