<!-- The default classes of figure.xml, included from the main file (written for overturn's
     tests). The top class sets every joint's type and a damping that changes no mass; the
     nested classes set the densities and the hinge kind. -->
<anything>
  <default>
    <joint type="hinge" damping="1" range="-70 70"/>
    <geom condim="1" density="1000"/>
    <default class="body">
      <geom type="capsule" density="985"/>
      <default class="limb">
        <geom density="1050"/>
      </default>
      <default class="twist">
        <joint type="hinge" axis="0 0 1" armature="0.01"/>
      </default>
    </default>
  </default>
</anything>
