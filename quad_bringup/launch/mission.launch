<!-- The mission on the base-station host: loads the scenario onto the master (/scenario, where the
     simulator reads its initial state: sim.launch scenario_param:=/scenario) and flies it: plans,
     sends the trajectory, measures, records the bag, prints one line per grasp. -->
<launch>
  <arg name="scenario" default="default" doc="name in quad_bringup/scenarios/ or a YAML path"/>
  <arg name="bag" default="$(optenv ROS_HOME /tmp)/grasp_demo.bag" doc="bag the mission records (none: no bag; the mission then subscribes only to what it measures)"/>
  <arg name="mission_required" default="true" doc="the launch ends when the mission does"/>
  <arg name="machine" default="localhost"/>
  <arg name="replan" default="true" doc="re-plan free-meeting picks in flight from the target estimate (false: plan once)"/>
  <arg name="replan_rate" default="10.0" doc="re-plans per second while the approach is flown [Hz]"/>
  <arg name="commit_time" default="0.6" doc="no re-plan within this of the grasp instant [s]"/>
  <arg name="scenario_file" value="$(eval arg('scenario') if arg('scenario').endswith('.yaml') else find('quad_bringup') + '/scenarios/' + arg('scenario') + '.yaml')"/>
  <arg name="manager" default="" doc="a nodelet manager to load the mission into (README, Nodelets); empty: a process"/>
  <machine name="localhost" address="127.0.0.1" default="true"/>

  <param name="/use_sim_time" value="true"/>
  <rosparam file="$(arg scenario_file)" command="load" ns="/scenario"/>
  <node machine="$(arg machine)" name="mission" pkg="$(eval 'nodelet' if manager else 'quad_bringup')" type="$(eval 'nodelet' if manager else 'mission')"
        args="$(eval ('load quad_bringup/Mission ' + manager) if manager else '')" output="screen"
        required="$(arg mission_required)">
    <param name="scenario_file" value="$(arg scenario_file)"/>
    <param name="bag" value="$(eval '' if arg('bag') == 'none' else arg('bag'))"/>
    <param name="replan" value="$(arg replan)"/>
    <param name="replan_rate" value="$(arg replan_rate)"/>
    <param name="commit_time" value="$(arg commit_time)"/>
  </node>
</launch>
