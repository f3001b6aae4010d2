<!--
  caerl: Ant (quadruped with a free-floating torso).

  Reproduces Gymnasium's `ant.xml`, i.e. the model loaded by Ant-v4 and Ant-v5
  (checked against Farama-Foundation/Gymnasium commit 3f0476a8; the file is
  unchanged since the gym -> Gymnasium rename).

  Physical parameters are taken from Gymnasium's model, MIT License,
    Copyright (c) 2016 OpenAI
    Copyright (c) 2022 Farama Foundation
  This file was written anew for caerl. The visual-only elements (textures,
  materials, skybox, light, tracking camera) are Gymnasium's, so that renders
  look the same; they do not change the dynamics.

  Notes:
  - qpos order: root free joint (x y z, qw qx qy qz), then hip_1, ankle_1,
    hip_2, ankle_2, hip_3, ankle_3, hip_4, ankle_4 (body order below).
  - The ACTUATOR order differs from the joint order (hip_4/ankle_4 first);
    this is the upstream action layout and must be kept.
  - qpos0 of the ankles (0) lies outside their joint ranges; upstream
    behaviour, limits act from the first step.
  - The <default> geom class also applies to the floor (margin 0.01,
    friction 1 0.5 0.5); the floor's values are written out in full.
  - The custom numeric "init_qpos" is carried over from upstream for
    completeness; the environments do not use it.
-->
<mujoco model="ant">
  <compiler angle="degree" inertiafromgeom="true"/>
  <option timestep="0.01" integrator="RK4"/>

  <!-- visual only: what Gymnasium renders (rgb_array) -->
  <asset>
    <texture type="skybox" builtin="gradient" rgb1="1 1 1" rgb2="0 0 0" width="100" height="100"/>
    <texture name="texgeom" type="cube" builtin="flat" mark="cross" width="127" height="1278"
             rgb1="0.8 0.6 0.4" rgb2="0.8 0.6 0.4" markrgb="1 1 1" random="0.01"/>
    <texture name="texplane" type="2d" builtin="checker" rgb1="0 0 0" rgb2="0.8 0.8 0.8"
             width="100" height="100"/>
    <material name="MatPlane" texture="texplane" texrepeat="60 60" reflectance="0.5" shininess="1"
              specular="1"/>
    <material name="geom" texture="texgeom" texuniform="true"/>
  </asset>

  <custom>
    <numeric name="init_qpos" data="0 0 0.55 1 0 0 0 0 1 0 -1 0 -1 0 1"/>
  </custom>

  <default>
    <joint limited="true" armature="1" damping="1"/>
    <geom contype="1" conaffinity="0" condim="3" density="5"
          friction="1 0.5 0.5" margin="0.01" rgba="0.8 0.6 0.4 1"/>
  </default>

  <worldbody>
    <light directional="true" cutoff="100" exponent="1" diffuse="1 1 1" specular="0.1 0.1 0.1"
           pos="0 0 1.3" dir="0 0 -1.3"/>
    <geom name="floor" type="plane" material="MatPlane" pos="0 0 0" size="40 40 40"
          contype="1" conaffinity="1" condim="3" friction="1 0.5 0.5"
          margin="0.01" rgba="0.8 0.9 0.8 1"/>

    <body name="torso" pos="0 0 0.75">
      <camera name="track" mode="trackcom" pos="0 -3 0.3" xyaxes="1 0 0 0 0 1"/>
      <joint name="root" type="free" pos="0 0 0"
             limited="false" armature="0" damping="0" margin="0.01"/>
      <geom name="torso_geom" type="sphere" pos="0 0 0" size="0.25"/>

      <body name="front_left_leg" pos="0 0 0">
        <geom name="aux_1_geom" type="capsule" fromto="0 0 0 0.2 0.2 0" size="0.08"/>
        <body name="aux_1" pos="0.2 0.2 0">
          <joint name="hip_1" type="hinge" pos="0 0 0" axis="0 0 1" range="-30 30"/>
          <geom name="left_leg_geom" type="capsule" fromto="0 0 0 0.2 0.2 0" size="0.08"/>
          <body pos="0.2 0.2 0">
            <joint name="ankle_1" type="hinge" pos="0 0 0" axis="-1 1 0" range="30 70"/>
            <geom name="left_ankle_geom" type="capsule" fromto="0 0 0 0.4 0.4 0" size="0.08"/>
          </body>
        </body>
      </body>

      <body name="front_right_leg" pos="0 0 0">
        <geom name="aux_2_geom" type="capsule" fromto="0 0 0 -0.2 0.2 0" size="0.08"/>
        <body name="aux_2" pos="-0.2 0.2 0">
          <joint name="hip_2" type="hinge" pos="0 0 0" axis="0 0 1" range="-30 30"/>
          <geom name="right_leg_geom" type="capsule" fromto="0 0 0 -0.2 0.2 0" size="0.08"/>
          <body pos="-0.2 0.2 0">
            <joint name="ankle_2" type="hinge" pos="0 0 0" axis="1 1 0" range="-70 -30"/>
            <geom name="right_ankle_geom" type="capsule" fromto="0 0 0 -0.4 0.4 0" size="0.08"/>
          </body>
        </body>
      </body>

      <body name="back_leg" pos="0 0 0">
        <geom name="aux_3_geom" type="capsule" fromto="0 0 0 -0.2 -0.2 0" size="0.08"/>
        <body name="aux_3" pos="-0.2 -0.2 0">
          <joint name="hip_3" type="hinge" pos="0 0 0" axis="0 0 1" range="-30 30"/>
          <geom name="back_leg_geom" type="capsule" fromto="0 0 0 -0.2 -0.2 0" size="0.08"/>
          <body pos="-0.2 -0.2 0">
            <joint name="ankle_3" type="hinge" pos="0 0 0" axis="-1 1 0" range="-70 -30"/>
            <geom name="third_ankle_geom" type="capsule" fromto="0 0 0 -0.4 -0.4 0" size="0.08"/>
          </body>
        </body>
      </body>

      <body name="right_back_leg" pos="0 0 0">
        <geom name="aux_4_geom" type="capsule" fromto="0 0 0 0.2 -0.2 0" size="0.08"/>
        <body name="aux_4" pos="0.2 -0.2 0">
          <joint name="hip_4" type="hinge" pos="0 0 0" axis="0 0 1" range="-30 30"/>
          <geom name="rightback_leg_geom" type="capsule" fromto="0 0 0 0.2 -0.2 0" size="0.08"/>
          <body pos="0.2 -0.2 0">
            <joint name="ankle_4" type="hinge" pos="0 0 0" axis="1 1 0" range="30 70"/>
            <geom name="fourth_ankle_geom" type="capsule" fromto="0 0 0 0.4 -0.4 0" size="0.08"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <!-- upstream action order: leg 4, leg 1, leg 2, leg 3 (hip, ankle each) -->
  <actuator>
    <motor joint="hip_4" gear="150" ctrllimited="true" ctrlrange="-1 1"/>
    <motor joint="ankle_4" gear="150" ctrllimited="true" ctrlrange="-1 1"/>
    <motor joint="hip_1" gear="150" ctrllimited="true" ctrlrange="-1 1"/>
    <motor joint="ankle_1" gear="150" ctrllimited="true" ctrlrange="-1 1"/>
    <motor joint="hip_2" gear="150" ctrllimited="true" ctrlrange="-1 1"/>
    <motor joint="ankle_2" gear="150" ctrllimited="true" ctrlrange="-1 1"/>
    <motor joint="hip_3" gear="150" ctrllimited="true" ctrlrange="-1 1"/>
    <motor joint="ankle_3" gear="150" ctrllimited="true" ctrlrange="-1 1"/>
  </actuator>
</mujoco>
