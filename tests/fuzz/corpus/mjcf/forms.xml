<mujoco model="forms">
  <compiler angle="degree" eulerseq="zXy" autolimits="true"/>
  <default>
    <joint axis="0 1 0" range="-120 120"/>
    <default class="arm"><joint axis="1 0 0"/><geom type="capsule" size="0.03 0.1"/></default>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="2 2 0.1"/>
    <body name="base" pos="0.1 0.2 1">
      <freejoint/>
      <geom name="base_box" type="box" size="0.1 0.2 0.05" euler="10 20 30"/>
      <body name="a" pos="0 0.2 0" quat="0.9 0.1 0.3 -0.2" childclass="arm">
        <joint name="a1"/>
        <geom name="a_cap" fromto="0 0 0 0.3 0.1 -0.2"/>
        <body name="b" pos="0.3 0.1 -0.2" axisangle="1 1 0 40">
          <joint name="b1" pos="0 0 0.05"/>
          <joint name="b2" axis="0 0 1" pos="0.02 0 0"/>
          <geom name="b_cap" pos="0.1 0 0" zaxis="1 0 1"/>
          <body name="c" pos="0.2 0 0" xyaxes="0 1 0 -1 0 1">
            <joint name="c1" class="arm" axis="0.3 0.4 0.5" limited="false"/>
            <geom name="c_sph" type="sphere" size="0.04" pos="0.05 0 0"/>
            <geom name="c_cyl" type="cylinder" size="0.02 0.05" euler="30 0 60"/>
          </body>
        </body>
      </body>
      <body name="d" pos="0 -0.2 0" euler="90 0 45">
        <joint name="d1" axis="0 0 1"/>
        <geom name="d_box" type="box" size="0.02 0.08 0.03" pos="0 0 0.1" axisangle="0 1 0 30"/>
        <geom name="d_zbox" type="box" size="0.02 0.03" fromto="0 0 0 0 0.1 -0.1"/>
      </body>
    </body>
  </worldbody>
</mujoco>
