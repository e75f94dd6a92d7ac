<mujoco model="floating">
  <worldbody>
    <body name="base"><freejoint name="float"/><geom type="box" size="0.1 0.1 0.1"/>
      <body name="link" pos="0 0 0.2"><joint name="j1" axis="0 0 1"/><geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.03"/></body>
    </body>
  </worldbody>
</mujoco>
