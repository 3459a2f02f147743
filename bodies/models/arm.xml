<!-- An arm of two links on a free base, written for overturn: the body of bodies/arm.toml as
     MJCF (bodies/arm_mjcf.toml schedules its joints). The base's and links' masses come from
     their geoms (inertiafromgeom="auto", density per geom); the forearm's body is turned by 90°
     about z (euler in degrees, the compiler's default), so its joint axis and geom are written
     in that turned frame; the joints take their type and axis from a default class. -->
<mujoco model="arm">
  <compiler eulerseq="xyz"/>
  <option timestep="0.001" gravity="0 0 0"/>
  <default>
    <joint type="hinge" axis="0 1 0"/>
    <default class="link">
      <geom density="50"/>
    </default>
  </default>
  <worldbody>
    <light pos="0 0 5"/>
    <body name="base">
      <freejoint name="float"/>
      <geom type="box" size="0.5 0.8 1.0" density="1"/>
      <site name="imu" pos="0 0 0"/>
      <body name="upper_arm" pos="0.55 0 0.8" childclass="link">
        <joint name="shoulder"/>
        <geom type="box" size="0.3 0.05 0.05" pos="0.3 0 0"/>
        <body name="forearm" pos="0.6 0 0" euler="0 0 90">
          <joint name="elbow" axis="1 0 0"/>
          <geom type="box" size="0.04 0.3 0.04" pos="0 -0.3 0"/>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor joint="shoulder"/>
    <motor joint="elbow"/>
  </actuator>
</mujoco>
