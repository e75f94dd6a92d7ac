<robot name="two_arms"><link name="torso"/><link name="l1"/><link name="r1"/>
<joint name="shoulder" type="revolute"><parent link="torso"/><child link="l1"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
<joint name="shoulder" type="revolute"><parent link="torso"/><child link="r1"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>
