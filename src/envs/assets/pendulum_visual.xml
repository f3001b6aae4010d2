<!--
  caerl: what Pendulum-v1 looks like on video. Pendulum-v1 is a classic-control env with no MuJoCo
  model (its dynamics are src/envs/pendulum.cpp); this model is visual only: the renderer sets the
  hinge to the env's angle theta and draws it. The look follows Gymnasium's pygame drawing: a white
  background, a red rod of length 1 and width 0.2 from a black axle, theta = 0 pointing up and
  positive theta turning counter-clockwise, the view spanning [-2.2, 2.2] in both axes at the axle.
-->
<mujoco model="pendulum (visual only)">
  <visual>
    <global offwidth="500" offheight="500"/>
    <headlight ambient="0.5 0.5 0.5" diffuse="0.5 0.5 0.5" specular="0 0 0"/>
  </visual>

  <asset>
    <material name="paper" rgba="1 1 1 1" emission="1"/>
  </asset>

  <worldbody>
    <!-- fovy 45: a half-span of 2.2 at the axle needs a distance of 2.2 / tan(22.5 deg) -->
    <camera name="front" pos="0 -5.3112 0" xyaxes="1 0 0 0 0 1" fovy="45"/>
    <geom name="background" type="plane" size="10 10 0.1" pos="0 0.5 0" zaxis="0 -1 0" material="paper"
          contype="0" conaffinity="0"/>
    <body name="pole">
      <joint name="theta" type="hinge" axis="0 -1 0"/>
      <geom name="rod" type="capsule" fromto="0 0 0 0 0 1" size="0.1" rgba="0.8 0.3 0.3 1"
            contype="0" conaffinity="0"/>
    </body>
    <geom name="axle" type="cylinder" fromto="0 -0.1 0 0 -0.15 0" size="0.05" rgba="0 0 0 1"
          contype="0" conaffinity="0"/>
  </worldbody>
</mujoco>
