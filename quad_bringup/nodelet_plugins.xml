<library path="lib/libquad_bringup_nodelets">
  <class name="quad_bringup/Mission" type="quad_bringup::MissionNodelet" base_class_type="nodelet::Nodelet">
    <description>The mission (the mission node's body): plans, flies, measures and records a scenario.</description>
  </class>
</library>
