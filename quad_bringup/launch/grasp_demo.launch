<!-- The whole pipeline on one machine, headless: simulator + radio link, planner + base station,
     onboard loop, and the mission that flies the scenario, records the bag and exits (ending the
     launch). To split it across hosts run base_station_host.launch, sim.launch scenario_param:=/scenario and
     onboard.launch, one per host (README, "Split across hosts"). -->
<launch>
  <arg name="scenario" default="default" doc="name in quad_bringup/scenarios/ or a YAML path"/>
  <arg name="bag" default="$(optenv ROS_HOME /tmp)/grasp_demo.bag" doc="bag the mission records (none: no bag; the mission then subscribes only to what it measures)"/>
  <arg name="rviz" default="false"/>
  <arg name="seed" default="0"/>
  <arg name="real_time_factor" default="1.0"/>
  <arg name="lockstep" default="false" doc="every node that closes the loop holds the simulator: runs as fast as the machine allows, and a seed repeats (README, Lockstep)"/>
  <arg name="planning_time_budget" default="$(eval 10.0 if arg('lockstep') else 1.0)" doc="planner wall-clock budget per request [s]; in lockstep 10 s, a backstop only: plans are budgeted in evaluations there, and the simulator waits while the mission plans"/>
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
  <arg name="snap_smoothing" default="auto" doc="the base station's snap smoothing [s]; auto: controller.yaml's 20 ms with C^3 transfers, 10 ms with C^4 (base_station.launch)"/>
  <arg name="search_c3_transfers" default="$(eval {'default': 'false', 'frontier': 'true'}[planner_preset])" doc="with transfer_continuity 4: the closure searches plan the thesis' C^3 transfers and the shaping makes them C^4 (the frontier configuration: true)"/>
  <arg name="rotor_force_margin" default="1.0" doc="planned rotor forces stay this far inside the vehicle's limits [N]: the feedback's headroom (base_station.launch)"/>
  <arg name="plan_max_tilt" default="1.2" doc="a tilt limit the whole plan keeps [rad] (the controller's max_tilt; 0: none; see the README, Optimality)"/>
  <arg name="link_drop_probability" default="0.01"/>
  <arg name="mission_required" default="true" doc="the launch ends when the mission does"/>
  <arg name="replan" default="true" doc="re-plan free-meeting picks in flight from the target estimate (false: plan once)"/>
  <arg name="replan_rate" default="10.0" doc="re-plans per second while the approach is flown [Hz]"/>
  <arg name="commit_time" default="0.6" doc="no re-plan within this of the grasp instant [s]"/>
  <arg name="nodelets" default="$(arg lockstep)" doc="the simulator, radio link, onboard loop, base station, target tracker and mission as nodelets of one process, /quad_pipeline (README, Nodelets): messages between them stay in memory; false: a process each, as on the lab's machines (the default in real time)"/>
  <arg name="manager" value="$(eval '/quad_pipeline' if nodelets else '')"/>

  <param name="/use_sim_time" value="true"/>
  <rosparam file="$(find quad_bringup)/config/vehicle.yaml" command="load"/>

  <include file="$(find quad_bringup)/launch/sim.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="lockstep" value="$(arg lockstep)"/>
    <arg name="clock_rate" value="$(eval 100.0 if arg('lockstep') else 1000.0)" doc="lockstep: /clock also at every instant a node asked for"/>
    <arg name="lockstep_participants" value="[/quad/base_station, /quad/radio_link, /quad/onboard_attitude, /quad/target_tracker, /mission]"/>
    <arg name="link_drop_probability" value="$(arg link_drop_probability)"/>
    <arg name="scenario_param" value="/scenario"/>
    <arg name="load_vehicle" value="false"/>
  </include>
  <include file="$(find quad_bringup)/launch/base_station.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="planning_time_budget" value="$(arg planning_time_budget)"/>
    <arg name="planner_preset" value="$(arg planner_preset)"/>
    <arg name="transfer_extra_points" value="$(arg transfer_extra_points)"/>
    <arg name="transfer_extra_yaw_points" value="$(arg transfer_extra_yaw_points)"/>
    <arg name="transfer_continuity" value="$(arg transfer_continuity)"/>
    <arg name="shape_approach" value="$(arg shape_approach)"/>
    <arg name="shape_margin" value="$(arg shape_margin)"/>
    <arg name="shape_rate_margin" value="$(arg shape_rate_margin)"/>
    <arg name="shape_motor_lag" value="$(arg shape_motor_lag)"/>
    <arg name="shape_refine_samples" value="$(arg shape_refine_samples)"/>
    <arg name="shape_solver" value="$(arg shape_solver)"/>
    <arg name="shape_samples_per_span" value="$(arg shape_samples_per_span)"/>
    <arg name="shape_coarsest_points" value="$(arg shape_coarsest_points)"/>
    <arg name="shape_stop_gain" value="$(arg shape_stop_gain)"/>
    <arg name="search_c3_transfers" value="$(arg search_c3_transfers)"/>
    <arg name="snap_smoothing" value="$(arg snap_smoothing)"/>
    <arg name="plan_max_tilt" value="$(arg plan_max_tilt)"/>
    <arg name="rotor_force_margin" value="$(arg rotor_force_margin)"/>
    <arg name="load_vehicle" value="false"/>
  </include>
  <include file="$(find quad_bringup)/launch/onboard.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="load_vehicle" value="false"/>
  </include>

  <!-- After the includes: they declare the default machine (127.0.0.1). A node before them would run on
       roslaunch's implicit one, whose address "localhost" a host without /etc/hosts cannot resolve. -->
  <node if="$(arg nodelets)" name="quad_pipeline" pkg="nodelet" type="nodelet" args="manager" output="screen" required="true"/>

  <include file="$(find quad_bringup)/launch/mission.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="scenario" value="$(arg scenario)"/>
    <arg name="bag" value="$(arg bag)"/>
    <arg name="mission_required" value="$(arg mission_required)"/>
    <arg name="replan" value="$(arg replan)"/>
    <arg name="replan_rate" value="$(arg replan_rate)"/>
    <arg name="commit_time" value="$(arg commit_time)"/>
  </include>

  <node if="$(arg rviz)" name="rviz" pkg="rviz" type="rviz" args="-d $(find quad_bringup)/config/grasp.rviz"/>
</launch>
