<robot name="two_arms"><link name="torso"/><link name="l1"/><link name="l2"/><link name="r1"/>
<joint name="left_shoulder" type="revolute"><parent link="torso"/><child link="l1"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
<joint name="left_elbow" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0.3 0 0"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
<joint name="right_shoulder" type="revolute"><parent link="torso"/><child link="r1"/><origin xyz="0 -0.4 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>
