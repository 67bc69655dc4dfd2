<mujoco model="leg">
  <default>
    <joint axis="0 1 0" range="-90 90"/>
    <geom contype="1" conaffinity="1"/>
    <default class="leg">
      <joint axis="1 0 0"/>
      <geom type="capsule" size="0.05 0.2"/>
      <default class="shin"><geom size="0.04"/></default>
    </default>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="1 1 0.1"/>
    <body name="torso" pos="0 0 1">
      <freejoint name="root"/>
      <geom name="torso_g" type="box" size="0.1 0.15 0.3"/>
      <geom name="eye" type="sphere" size="0.02" pos="0 0 0.4" contype="0" conaffinity="0"/>
      <geom name="head" type="mesh" mesh="head"/>
      <body name="thigh" pos="0 0.1 -0.3" euler="0 0 90" childclass="leg">
        <joint name="hip"/>
        <geom name="thigh_g" fromto="0 0 0 0 0 -0.4"/>
        <body name="shin" pos="0 0 -0.4">
          <joint name="knee" range="0 150"/>
          <geom name="shin_g" class="shin" pos="0 0 -0.2"/>
        </body>
      </body>
    </body>
  </worldbody>
  <contact><pair geom1="thigh_g" geom2="torso_g"/><exclude body1="torso" body2="shin"/></contact>
</mujoco>
