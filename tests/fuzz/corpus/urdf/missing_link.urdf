<?xml version="1.0"?>
<!-- A joint whose child link is not defined: urdfdom rejects the model. -->
<robot name="broken">
  <link name="base_link"/>
  <joint name="j1" type="revolute">
    <parent link="base_link"/>
    <child link="link_that_does_not_exist"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/>
  </joint>
</robot>
