<!-- A probe whose masses come from meshes (written for overturn's tests): the base a box with
     an L-shaped OBJ mesh bolted on, an arm carrying a binary STL octahedron on a hinge, a
     turned OBJ box on a slide scaled by its mesh asset, and a visual mesh of mass 0, and a box with two MuJoCo .msh meshes on a ball joint in a turned body. Meshes are
     found through the compiler's meshdir. -->
<mujoco model="probe">
  <compiler meshdir="meshes" angle="radian"/>
  <default>
    <mesh scale="1 1 1"/>
    <default class="visual">
      <geom contype="0" conaffinity="0" group="2" mass="0"/>
    </default>
  </default>
  <asset>
    <mesh name="ell" file="lshape.obj"/>
    <mesh file="octa_binary.stl" inertia="exact"/>
    <mesh name="brick" file="box_rot.obj" scale="0.5 0.8 1.2"/>
    <mesh name="shell" file="lshape.obj" inertia="shell"/>
    <mesh file="octa.msh"/>
    <mesh file="octa_normals.msh" scale="1.2 0.8 1"/>
    <texture name="grid" type="2d" builtin="checker" width="8" height="8" rgb1="0 0 0" rgb2="1 1 1"/>
    <material name="grey" rgba="0.5 0.5 0.5 1"/>
  </asset>
  <worldbody>
    <body name="base">
      <freejoint/>
      <geom type="box" size="0.6 0.4 0.3" density="800"/>
      <geom type="mesh" mesh="ell" pos="0.2 0.1 0.35" euler="0.3 0 0.2" density="300"/>
      <geom type="mesh" mesh="ell" class="visual" material="grey"/>
      <body name="arm" pos="0.6 0 0">
        <joint name="swing" axis="0 0 1"/>
        <geom type="mesh" mesh="octa_binary" pos="0.3 0 0" density="500"/>
        <geom type="capsule" fromto="0 0 0 0.25 0 0" size="0.03" density="900"/>
        <body name="slider" pos="0.5 0 0" quat="0.9 0.1 0.3 0.2">
          <joint name="push" type="slide" axis="1 0 0"/>
          <geom type="mesh" mesh="brick" mass="0.4"/>
        </body>
      </body>
      <body name="gimbal" pos="0 0.5 0" euler="0.5 0.3 0.2">
        <joint name="gimbal" type="ball" pos="0 0 0.05"/>
        <geom type="box" size="0.05 0.1 0.2" pos="0.02 0 0.1" density="600"/>
        <geom type="mesh" mesh="octa" pos="0 0.1 0.4" density="400"/>
        <geom type="mesh" mesh="octa_normals" pos="0 -0.2 0.3" euler="0.1 0.2 0.3" density="300"/>
      </body>
      <body name="flap" pos="-0.6 0 0">
        <joint name="flap" axis="0 1 0" pos="0 0 0.1"/>
        <geom type="mesh" mesh="shell" density="20" contype="0" conaffinity="0"/>
      </body>
    </body>
  </worldbody>
</mujoco>
