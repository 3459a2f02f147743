<!-- An arm with a two-finger gripper (written for overturn's tests): the fingers follow the
     wrist's opening through joint equalities (one the mirror of the other, one by a quadratic
     with references), a tendon equality and an inactive equality are skipped; one body holds
     a hinge and a slide. -->
<mujoco model="gripper">
  <compiler angle="radian"/>
  <default>
    <joint damping="0.1"/>
    <default class="finger">
      <joint type="slide" axis="0 1 0" range="-0.05 0.05"/>
      <geom type="box" size="0.01 0.005 0.04" density="2000"/>
    </default>
  </default>
  <worldbody>
    <body name="hub">
      <geom type="cylinder" size="0.4 0.2" density="500"/>
      <body name="boom" pos="0.45 0 0">
        <joint name="boom" axis="0 0 1"/>
        <joint name="reach" type="slide" axis="1 0 0" pos="0.1 0 0"/>
        <geom type="capsule" fromto="0 0 0 0.5 0 0" size="0.04" density="700"/>
        <body name="palm" pos="0.55 0 0">
          <joint name="wrist" axis="1 0 0" ref="0.1"/>
          <geom type="box" size="0.03 0.05 0.02" density="900"/>
          <body name="finger_a" pos="0.04 0.02 0" childclass="finger">
            <joint name="finger_a" ref="0.005"/>
            <geom pos="0.03 0 0"/>
          </body>
          <body name="finger_b" pos="0.04 -0.02 0" childclass="finger">
            <joint name="finger_b"/>
            <geom pos="0.03 0 0"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <tendon>
    <fixed name="fingers"><joint joint="finger_a" coef="1"/><joint joint="finger_b" coef="1"/></fixed>
    <fixed name="spare"><joint joint="finger_a" coef="1"/></fixed>
  </tendon>
  <equality>
    <joint name="mirror" joint1="finger_b" joint2="finger_a" polycoef="0 -1 0 0 0"/>
    <joint name="open" joint1="finger_a" joint2="wrist" polycoef="0.002 0.03 -0.01"/>
    <tendon tendon1="fingers" tendon2="spare"/>
    <joint joint1="boom" joint2="reach" active="false"/>
  </equality>
  <actuator>
    <position joint="wrist" kp="5"/>
  </actuator>
</mujoco>
