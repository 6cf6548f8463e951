<library path="lib/libquad_se3_controller_nodelets">
  <class name="quad_se3_controller/OnboardAttitude" type="quad_se3_controller::OnboardAttitudeNodelet"
         base_class_type="nodelet::Nodelet">
    <description>The onboard attitude loop (the onboard_attitude node's body).</description>
  </class>
  <class name="quad_se3_controller/BaseStation" type="quad_se3_controller::BaseStationNodelet"
         base_class_type="nodelet::Nodelet">
    <description>The base station (the base_station node's body).</description>
  </class>
  <class name="quad_se3_controller/TargetTracker" type="quad_se3_controller::TargetTrackerNodelet"
         base_class_type="nodelet::Nodelet">
    <description>The target tracker (the target_tracker node's body).</description>
  </class>
</library>
