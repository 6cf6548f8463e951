<library path="lib/libquad_sim_ode_nodelets">
  <class name="quad_sim_ode/Sim" type="quad_sim_ode::SimNodelet" base_class_type="nodelet::Nodelet">
    <description>The simulator (the quad_sim node's body): physics, sensors, /clock, lockstep.</description>
  </class>
  <class name="quad_sim_ode/RadioLink" type="quad_sim_ode::RadioLinkNodelet" base_class_type="nodelet::Nodelet">
    <description>The radio link emulator (the radio_link node's body).</description>
  </class>
</library>
