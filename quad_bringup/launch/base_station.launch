<!-- Base-station machine: the planner service (/plan_grasp), the SE(3) base-station controller
     (motion capture -> attitude commands over the radio link) and the target tracker
     (/target/mocap/pose -> /target/estimate). -->
<launch>
  <arg name="machine" default="localhost" doc="machine the base-station nodes run on (plain ROS multi-machine)"/>
  <arg name="planning_time_budget" default="1.0" doc="planner wall-clock budget per request [s]"/>
  <arg name="controller" default="true" doc="also start the base-station controller"/>
  <arg name="rotor_force_margin" default="1.0" doc="planned rotor forces stay this far inside the limits [N]"/>
  <arg name="planner_preset" default="default" doc="the planner configuration the transfer and shape_* args default to: default (10 + 5 extra points, C^3, rate margin 0.15: what every rostest but one flies) or frontier (13 + 15 C^4 points planned through the 20 ms motor lag at rate margin 0.01: 53 % shorter than the thesis space in planning, 1.28 of the vehicle&apos;s minimum; the rostest pipeline_frontier_pick_and_place; README, Optimality); an arg given explicitly overrides its preset value"/>
  <arg name="transfer_extra_points" default="$(eval {'default': '10', 'frontier': '13'}[planner_preset])" doc="k extra position control points per transfer, placed by the planner (shorter plans; README, Optimality); 0: the thesis' transfers"/>
  <arg name="transfer_extra_yaw_points" default="$(eval {'default': '5', 'frontier': '15'}[planner_preset])" doc="with transfer_extra_points > 0: that many extra yaw control points too"/>
  <arg name="transfer_continuity" default="$(eval {'default': '3', 'frontier': '4'}[planner_preset])" doc="3: the thesis' C^3 transfers; 4: C^4 transfers (degree 5), whose planned rotor forces have no steps"/>
  <arg name="shape_approach" default="true" doc="with transfer_extra_points > 0: reshape a fixed meeting's approach too (false: only the departure; both fly within the rostests' bounds since the base station projects the thrust on the attitude predicted for the acting instant)"/>
  <arg name="shape_margin" default="0.0" doc="with transfer_extra_points > 0: the shaped transfers keep this much more inside the planning margin [N]"/>
  <arg name="shape_rate_margin" default="$(eval {'default': '0.15', 'frontier': '0.01'}[planner_preset])" doc="with transfer_extra_points > 0: the shaped transfers keep this much more room from the rotor limits per (rad/s)^2 of roll and pitch rate [N s^2/rad^2]"/>
  <arg name="shape_motor_lag" default="$(eval {'default': '0.0', 'frontier': '0.02'}[planner_preset])" doc="with transfer_extra_points > 0: the rotors' first-order lag [s] the shaped transfers are planned through: their rotor limits bound the command F + tau dF/dt that makes the planned forces, not the forces (0: the forces; README, Optimality)"/>
  <arg name="shape_refine_samples" default="true" doc="with transfer_extra_points > 0: where a shaped transfer breaks the limits between its constraint samples, those instants become samples (false: every constraint is backed off by twice the violation, the library's default)"/>
  <arg name="shape_solver" default="sqp" doc="with transfer_extra_points > 0: what places the extra points, sqp (the planner's own, several times faster with many points) or slsqp (NLopt's SLSQP, the library's default)"/>
  <arg name="shape_samples_per_span" default="$(eval {'default': '6', 'frontier': '3'}[planner_preset])" doc="with transfer_extra_points > 0: constraint samples per knot span of a shaped transfer (the frontier configuration: 3; README, Optimality)"/>
  <arg name="shape_coarsest_points" default="$(eval {'default': '1', 'frontier': '5'}[planner_preset])" doc="with transfer_extra_points > 0: the shaping's continuation has no level with fewer extra points than this (1: down to the fewest; the frontier configuration: 5)"/>
  <arg name="shape_stop_gain" default="$(eval {'default': '0.00003', 'frontier': '0.001'}[planner_preset])" doc="with shape_solver sqp: the SQP stops where its step predicts less than this share of T to gain (the frontier configuration: 0.001)"/>
  <arg name="snap_smoothing" default="auto" doc="the base station's snap smoothing [s] (controller.yaml); auto: controller.yaml's (20 ms) with C^3 transfers, whose snap steps at the knots, and 10 ms with C^4 transfers (transfer_continuity 4), whose snap is continuous: there +-20 ms blurs the feed-forward the closures need, and none lets the rotors touch their limits (README, Notes: &quot;Less snap smoothing for C^4 plans&quot;)"/>
  <arg name="search_c3_transfers" default="$(eval {'default': 'false', 'frontier': 'true'}[planner_preset])" doc="with transfer_continuity 4: the closure searches plan the thesis' C^3 transfers and the shaping makes them C^4 (the frontier configuration: true)"/>
  <arg name="plan_max_tilt" default="1.2" doc="a tilt limit the whole plan keeps [rad] (the controller's max_tilt; 0: none; see the README, Optimality)"/>
  <arg name="controller_required" default="true" doc="end the launch when the base-station controller dies (false: the planner keeps serving; the vehicle's failsafe lands it)"/>
  <arg name="load_vehicle" default="true" doc="load config/vehicle.yaml at /vehicle, where every node finds it (an including launch file that already did passes false)"/>
  <arg name="manager" default="" doc="a nodelet manager to load these nodes into (README, Nodelets); empty: a process each"/>
  <machine name="localhost" address="127.0.0.1" default="true"/>

  <param name="/use_sim_time" value="true" if="$(arg controller)"/>
  <rosparam if="$(arg load_vehicle)" file="$(find quad_bringup)/config/vehicle.yaml" command="load"/>

  <node machine="$(arg machine)" name="plan_grasp_server" pkg="quad_grasp_planner" type="plan_grasp_server"
        output="screen" required="true">
    <param name="time_budget" value="$(arg planning_time_budget)"/>
    <param name="rotor_force_margin" value="$(arg rotor_force_margin)"/>
    <param name="transfer_extra_points" value="$(arg transfer_extra_points)"/>
    <param name="transfer_extra_yaw_points" value="$(arg transfer_extra_yaw_points)"/>
    <param name="transfer_continuity" value="$(arg transfer_continuity)"/>
    <param name="shape_approach" value="$(arg shape_approach)"/>
    <param name="shape_margin" value="$(arg shape_margin)"/>
    <param name="shape_rate_margin" value="$(arg shape_rate_margin)"/>
    <param name="shape_motor_lag" value="$(arg shape_motor_lag)"/>
    <param name="shape_refine_samples" value="$(arg shape_refine_samples)"/>
    <param name="shape_solver" value="$(arg shape_solver)"/>
    <param name="shape_samples_per_span" value="$(arg shape_samples_per_span)"/>
    <param name="shape_coarsest_points" value="$(arg shape_coarsest_points)"/>
    <param name="shape_stop_gain" value="$(arg shape_stop_gain)"/>
    <param name="search_c3_transfers" value="$(arg search_c3_transfers)"/>
    <param name="plan_max_tilt" value="$(arg plan_max_tilt)"/>
  </node>

  <group ns="quad" if="$(arg controller)">
    <node machine="$(arg machine)" name="base_station" pkg="$(eval 'nodelet' if manager else 'quad_se3_controller')" type="$(eval 'nodelet' if manager else 'base_station')"
          args="$(eval ('load quad_se3_controller/BaseStation ' + manager) if manager else '')"
          output="screen" required="$(arg controller_required)">
      <rosparam file="$(find quad_bringup)/config/controller.yaml" command="load"/>
      <param name="snap_smoothing" value="0.01" if="$(eval snap_smoothing == 'auto' and int(transfer_continuity) == 4)"/>
      <param name="snap_smoothing" value="$(arg snap_smoothing)" unless="$(eval snap_smoothing == 'auto')"/>
    </node>
    <node machine="$(arg machine)" name="target_tracker" pkg="$(eval 'nodelet' if manager else 'quad_se3_controller')" type="$(eval 'nodelet' if manager else 'target_tracker')"
          args="$(eval ('load quad_se3_controller/TargetTracker ' + manager) if manager else '')" output="screen">
      <rosparam file="$(find quad_bringup)/config/controller.yaml" command="load"/>
    </node>
  </group>
</launch>
