<!-- A parallelogram linkage on a free frame (written for overturn's tests): two cranks turned
     together by a joint equality, a coupler counter-turned by another, its end held on the
     second crank's tip by a connect equality; a tab held at its hinge's zero and welded to the
     coupler. The loop closes for any crank angle. -->
<mujoco model="linkage">
  <compiler angle="radian"/>
  <worldbody>
    <body name="frame">
      <freejoint/>
      <geom type="box" size="0.3 0.4 0.1" density="500"/>
      <body name="crank_a" pos="0.35 -0.15 0">
        <joint name="crank_a" axis="0 0 1"/>
        <geom type="capsule" fromto="0 0 0 0.4 0 0" size="0.02" density="800"/>
        <body name="coupler" pos="0.4 0 0">
          <joint name="coupler" axis="0 0 1"/>
          <geom type="capsule" fromto="0 0 0 0 0.3 0" size="0.02" density="800"/>
          <body name="tab" pos="0 0.15 0.03">
            <joint name="tab" axis="1 0 0"/>
            <geom type="box" size="0.02 0.05 0.01" density="900"/>
          </body>
        </body>
      </body>
      <body name="crank_b" pos="0.35 0.15 0">
        <joint name="crank_b" axis="0 0 1"/>
        <geom type="capsule" fromto="0 0 0 0.4 0 0" size="0.02" density="800"/>
      </body>
    </body>
  </worldbody>
  <equality>
    <joint joint1="crank_b" joint2="crank_a"/>
    <joint joint1="coupler" joint2="crank_a" polycoef="0 -1 0 0 0"/>
    <joint joint1="tab"/>
    <connect body1="coupler" body2="crank_b" anchor="0 0.3 0"/>
    <weld body1="coupler" body2="tab"/>
  </equality>
</mujoco>
