<robot name="tilted">
  <link name="base"/>
  <link name="a"/> <link name="b"/> <link name="c"/> <link name="d"/>
  <link name="flange"><inertial><origin xyz="0 0.02 0.03"/><mass value="0.3"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/>
    <origin xyz="0 0 0.2" rpy="0.1 0.2 0.3"/><axis xyz="0.3 0.4 0.866"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j2" type="prismatic"><parent link="a"/><child link="b"/>
    <origin xyz="0.1 0 0.3" rpy="-0.4 0 0"/><axis xyz="1 1 0"/>
    <limit lower="-0.2" upper="0.2" effort="1" velocity="1"/></joint>
  <joint name="fixed_mid" type="fixed"><parent link="b"/><child link="c"/>
    <origin xyz="0.05 0.05 0" rpy="0 0.5 0"/></joint>
  <joint name="j3" type="continuous"><parent link="c"/><child link="d"/>
    <origin xyz="0 0.3 0"/><axis xyz="0 1 0"/></joint>
  <joint name="tool" type="fixed"><parent link="d"/><child link="flange"/>
    <origin xyz="0 0 0.1"/></joint>
</robot>
