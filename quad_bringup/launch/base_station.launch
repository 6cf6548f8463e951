<!-- Base-station machine: the planner service (and the SE(3) base-station controller once it lands).
     Vehicle parameters come from config/vehicle.yaml (required by every node that reads them). -->
<launch>
  <arg name="machine" default="localhost" doc="machine the base-station nodes run on (plain ROS multi-machine)"/>
  <arg name="planning_time_budget" default="1.0" doc="planner wall-clock budget per request [s]"/>
  <machine name="localhost" address="localhost" default="true"/>

  <rosparam file="$(find quad_bringup)/config/vehicle.yaml" command="load"/>

  <node machine="$(arg machine)" name="plan_grasp_server" pkg="quad_grasp_planner" type="plan_grasp_server"
        output="screen" required="true">
    <param name="time_budget" value="$(arg planning_time_budget)"/>
  </node>
</launch>
