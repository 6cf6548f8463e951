<!-- Everything of the base-station host when the suite is split across machines (README, "Split
     across hosts"): the planner service, the base-station controller, and the mission with its
     scenario. Start it first: it brings up the master here (ROS_MASTER_URI of every host points to
     this one). The simulator host then runs sim.launch scenario_param:=/scenario (it waits for the
     scenario) and the onboard host onboard.launch. The controller keeps the vehicle hovering after the
     mission; Ctrl-C ends it (mission_required:=true ends it with the mission instead). -->
<launch>
  <arg name="scenario" default="default" doc="name in quad_bringup/scenarios/ or a YAML path"/>
  <arg name="bag" default="$(optenv ROS_HOME /tmp)/grasp_demo.bag" doc="bag the mission records (none: no bag; the mission then subscribes only to what it measures)"/>
  <arg name="planning_time_budget" default="1.0"/>
  <arg name="mission_required" default="false" doc="end this launch (and so the base station) with the mission"/>
  <arg name="lockstep" default="false" doc="the split in lockstep (README, Lockstep): sets /lockstep before these nodes start; run sim.launch with lockstep:=true real_time_factor:=0 and its participants"/>
  <arg name="planner_preset" default="default" doc="base_station.launch's: default or frontier (README, Optimality)"/>
  <param name="/lockstep" value="$(arg lockstep)"/>
  <include file="$(find quad_bringup)/launch/base_station.launch">
    <arg name="planning_time_budget" value="$(arg planning_time_budget)"/>
    <arg name="planner_preset" value="$(arg planner_preset)"/>
  </include>
  <include file="$(find quad_bringup)/launch/mission.launch">
    <arg name="scenario" value="$(arg scenario)"/>
    <arg name="bag" value="$(arg bag)"/>
    <arg name="mission_required" value="$(arg mission_required)"/>
  </include>
</launch>
