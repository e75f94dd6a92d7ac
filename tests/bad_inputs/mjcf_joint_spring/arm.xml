<mujoco model="spring">
  <worldbody>
    <body name="a"><joint name="j1" axis="0 0 1" stiffness="5"/><geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.03"/></body>
  </worldbody>
</mujoco>
