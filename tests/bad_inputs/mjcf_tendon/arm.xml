<mujoco model="tendon">
  <worldbody>
    <body name="a"><joint name="j1" axis="0 0 1"/><geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.03"/>
      <body name="b" pos="0.3 0 0"><joint name="j2" axis="0 0 1"/><geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.03"/></body>
    </body>
  </worldbody>
  <tendon><fixed name="couple"><joint joint="j1" coef="1"/><joint joint="j2" coef="-1"/></fixed></tendon>
</mujoco>
