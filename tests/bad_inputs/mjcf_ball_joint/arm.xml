<mujoco model="ball">
  <worldbody>
    <body name="link"><joint name="shoulder" type="ball"/><geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.03"/></body>
  </worldbody>
</mujoco>
