<!--
  caerl: Walker2d (planar biped).

  Reproduces Gymnasium's `walker2d.xml`, i.e. the model loaded by Walker2d-v4
  in Gymnasium >= 0.29.0 (local-coordinate version; checked against
  Farama-Foundation/Gymnasium commit 3f0476a8; NOT walker2d_v5.xml). On
  MuJoCo 2.2.2 it compiles to the same physics as the upstream file and as the
  older global-coordinate version (gym 0.24 - Gymnasium 0.28).

  Physical parameters are taken from Gymnasium's model, MIT License,
    Copyright (c) 2016 OpenAI
    Copyright (c) 2022 Farama Foundation
  This file was written anew for caerl. The visual-only elements (textures,
  materials, skybox, light, tracking camera) are Gymnasium's, so that renders
  look the same; they do not change the dynamics.

  Notes:
  - The feet have different friction on purpose (right 0.9, left 1.9), as in
    the upstream v4 model. Do not "fix" this.
  - Some lengths are not round decimals (e.g. 0.19999999999999996); they are
    the exact doubles produced by the upstream global->local conversion and
    are kept so that the compiled model is bit-identical.
  - The <default> geom class also applies to the floor; the floor's values
    are nevertheless written out in full.
  - qpos/qvel order: rootx, rootz, rooty, thigh_joint, leg_joint, foot_joint,
    thigh_left_joint, leg_left_joint, foot_left_joint.
-->
<mujoco model="walker2d">
  <compiler angle="degree" inertiafromgeom="true"/>
  <option timestep="0.002" integrator="RK4"/>

  <!-- visual only: what Gymnasium renders (rgb_array) -->
  <asset>
    <texture type="skybox" builtin="gradient" rgb1="0.4 0.5 0.6" rgb2="0 0 0" width="100" height="100"/>
    <texture name="texgeom" type="cube" builtin="flat" mark="cross" width="127" height="1278"
             rgb1="0.8 0.6 0.4" rgb2="0.8 0.6 0.4" markrgb="1 1 1" random="0.01"/>
    <texture name="texplane" type="2d" builtin="checker" rgb1="0 0 0" rgb2="0.8 0.8 0.8"
             width="100" height="100"/>
    <material name="MatPlane" texture="texplane" texrepeat="60 60" reflectance="0.5" shininess="1"
              specular="1"/>
    <material name="geom" texture="texgeom" texuniform="true"/>
  </asset>

  <default>
    <joint limited="true" armature="0.01" damping="0.1"/>
    <geom contype="1" conaffinity="0" condim="3" density="1000"
          friction="0.7 0.1 0.1" rgba="0.8 0.6 0.4 1"/>
  </default>

  <worldbody>
    <light directional="true" cutoff="100" exponent="1" diffuse="1 1 1" specular="0.1 0.1 0.1"
           pos="0 0 1.3" dir="0 0 -1.3"/>
    <geom name="floor" type="plane" material="MatPlane" pos="0 0 0" size="40 40 40"
          contype="1" conaffinity="1" condim="3" friction="0.7 0.1 0.1"
          rgba="0.8 0.9 0.8 1"/>

    <body name="torso" pos="0 0 1.25">
      <camera name="track" mode="trackcom" pos="0 -3 -0.25" xyaxes="1 0 0 0 0 1"/>
      <joint name="rootx" type="slide" pos="0 0 -1.25" axis="1 0 0"
             limited="false" armature="0" damping="0" stiffness="0"/>
      <joint name="rootz" type="slide" pos="0 0 -1.25" axis="0 0 1" ref="1.25"
             limited="false" armature="0" damping="0" stiffness="0"/>
      <joint name="rooty" type="hinge" pos="0 0 0" axis="0 1 0"
             limited="false" armature="0" damping="0" stiffness="0"/>
      <geom name="torso_geom" type="capsule" size="0.05 0.19999999999999996"
            friction="0.9 0.1 0.1"/>

      <!-- right leg -->
      <body name="thigh" pos="0 0 -0.19999999999999996">
        <joint name="thigh_joint" type="hinge" pos="0 0 0" axis="0 -1 0" range="-150 0"/>
        <geom name="thigh_geom" type="capsule" pos="0 0 -0.2250000000000001"
              size="0.05 0.22500000000000003" friction="0.9 0.1 0.1"/>

        <body name="leg" pos="0 0 -0.7000000000000001">
          <joint name="leg_joint" type="hinge" pos="0 0 0.25" axis="0 -1 0" range="-150 0"/>
          <geom name="leg_geom" type="capsule" size="0.04 0.25" friction="0.9 0.1 0.1"/>

          <body name="foot" pos="0.2 0 -0.35">
            <joint name="foot_joint" type="hinge" pos="-0.2 0 0.1" axis="0 -1 0" range="-45 45"/>
            <geom name="foot_geom" type="capsule" pos="-0.1 0 0.1"
                  quat="0.7071067811865476 0 -0.7071067811865475 0"
                  size="0.06 0.1" friction="0.9 0.1 0.1"/>
          </body>
        </body>
      </body>

      <!-- left leg: same geometry as the right leg, except foot friction -->
      <body name="thigh_left" pos="0 0 -0.19999999999999996">
        <joint name="thigh_left_joint" type="hinge" pos="0 0 0" axis="0 -1 0" range="-150 0"/>
        <geom name="thigh_left_geom" type="capsule" pos="0 0 -0.2250000000000001"
              size="0.05 0.22500000000000003" friction="0.9 0.1 0.1"
              rgba="0.7 0.3 0.6 1"/>

        <body name="leg_left" pos="0 0 -0.7000000000000001">
          <joint name="leg_left_joint" type="hinge" pos="0 0 0.25" axis="0 -1 0" range="-150 0"/>
          <geom name="leg_left_geom" type="capsule" size="0.04 0.25" friction="0.9 0.1 0.1"
                rgba="0.7 0.3 0.6 1"/>

          <body name="foot_left" pos="0.2 0 -0.35">
            <joint name="foot_left_joint" type="hinge" pos="-0.2 0 0.1" axis="0 -1 0" range="-45 45"/>
            <geom name="foot_left_geom" type="capsule" pos="-0.1 0 0.1"
                  quat="0.7071067811865476 0 -0.7071067811865475 0"
                  size="0.06 0.1" friction="1.9 0.1 0.1" rgba="0.7 0.3 0.6 1"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor joint="thigh_joint" gear="100" ctrllimited="true" ctrlrange="-1 1"/>
    <motor joint="leg_joint" gear="100" ctrllimited="true" ctrlrange="-1 1"/>
    <motor joint="foot_joint" gear="100" ctrllimited="true" ctrlrange="-1 1"/>
    <motor joint="thigh_left_joint" gear="100" ctrllimited="true" ctrlrange="-1 1"/>
    <motor joint="leg_left_joint" gear="100" ctrllimited="true" ctrlrange="-1 1"/>
    <motor joint="foot_left_joint" gear="100" ctrllimited="true" ctrlrange="-1 1"/>
  </actuator>
</mujoco>
