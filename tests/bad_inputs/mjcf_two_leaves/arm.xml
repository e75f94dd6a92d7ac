<mujoco model="fork">
  <worldbody>
    <body name="a"><joint name="j1" axis="0 0 1"/><geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.03"/>
      <body name="left" pos="0.3 0.1 0"><joint name="j2" axis="0 0 1"/><geom type="sphere" size="0.03"/></body>
      <body name="right" pos="0.3 -0.1 0"><geom type="sphere" size="0.03"/></body>
    </body>
  </worldbody>
</mujoco>
