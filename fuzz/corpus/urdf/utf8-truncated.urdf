<robot name="panda_like">
  <link name="panda_link0"><collision><origin xyz="-0.04 0 0.05"/><geometry><box size="0.2 0.15 0.1"/></geometry></collision></link>
  <joint name="panda_joi€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€/€€€€€€€€nt1" type="revolute"><parent link="panda_link0"/><child link="panda_link2"/>
    <origin xyz="0 0 0.333" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.175"/></joint>
  <link name="panda_link1"><collision><origin xyz="0 0 -0.1"/><geometry><cylinder radius="0.06" length="0.12"/></geometry></collision></link>
  <joint name="panda_joint2" type="revolute"><parent link="panda_link1"/><child lnk="panda_link2"/><child link="panda_link3"/>
    <origin xyz="0 -0.316 0" rpy="1.570796326794897 0 0"/><axis xyz="0 0 1"/><limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.175"/></joint>
  <link name="panda_link3"/>
  <joint name="panda_joint4" type="revolute">p<arent link="panda_link3"/><child link="panda_link4"/>igin xyz="-0.0825 0.384 0" rpy="-1.5707963267нннн
