<!--
  caerl: InvertedPendulum (cart-pole on a rail, pole hinged on the cart).

  Reproduces Gymnasium's `inverted_pendulum.xml`, i.e. the model loaded by
  InvertedPendulum-v4 and -v5 (checked against Farama-Foundation/Gymnasium
  commit 3f0476a8; unchanged since the gym -> Gymnasium rename apart from
  whitespace).

  Physical parameters are taken from Gymnasium's model, MIT License,
    Copyright (c) 2016 OpenAI
    Copyright (c) 2022 Farama Foundation
  This file was written anew for caerl. Upstream has no visual-only elements
  besides colours; its commented-out ground and second pole are not carried
  over.

  Notes:
  - There is no floor, and every geom has contype 0, so nothing collides.
  - The quaternion 0.707 0 0.707 0 (normalised by the compiler) is kept as
    written upstream so that the compiled orientation is bit-identical.
  - qpos/qvel order: slider (cart x), hinge (pole angle).
-->
<mujoco model="inverted pendulum">
  <compiler angle="degree" inertiafromgeom="true"/>
  <option timestep="0.02" integrator="RK4" gravity="0 0 -9.81"/>
  <size nstack="3000"/>

  <default>
    <joint limited="true" armature="0" damping="1"/>
    <geom contype="0" conaffinity="1" friction="1 0.1 0.1" rgba="0.7 0.7 0 1"/>
  </default>

  <worldbody>
    <geom name="rail" type="capsule" pos="0 0 0" quat="0.707 0 0.707 0" size="0.02 1"
          rgba="0.3 0.3 0.7 1"/>

    <body name="cart" pos="0 0 0">
      <joint name="slider" type="slide" pos="0 0 0" axis="1 0 0" range="-1 1"/>
      <geom name="cart" type="capsule" pos="0 0 0" quat="0.707 0 0.707 0" size="0.1 0.1"/>

      <body name="pole" pos="0 0 0">
        <joint name="hinge" type="hinge" pos="0 0 0" axis="0 1 0" range="-90 90"/>
        <geom name="cpole" type="capsule" fromto="0 0 0 0.001 0 0.6" size="0.049"
              rgba="0 0.7 0.7 1"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="slide" joint="slider" gear="100" ctrllimited="true" ctrlrange="-3 3"/>
  </actuator>
</mujoco>
