<robot name="m">
  <link name="a"/><link name="b"><collision><geometry><cylinder radius="0.1" length="0.02"/></geometry></collision></link><link name="c"/>
  <joint name="j1" type="prismatic"><parent link="a"/><child link="b"/><axis xyz="1 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="j2" type="continuous"><parent link="b"/><child link="c"/><origin xyz="0.1 0.2 0.3" rpy="0.4 0.5 0.6"/><axis xyz="0 -1 0"/></joint>
</robot>
