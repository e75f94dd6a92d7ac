<mujoco model="bad">
  <worldbody>
    <body name="a"><joint name="j1" type="hing"/><geom type="sphere" size="0.1"/></body>
  </worldbody>
</mujoco>
