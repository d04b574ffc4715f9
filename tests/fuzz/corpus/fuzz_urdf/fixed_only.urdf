<robot name="fixed">
  <link name="a"><visual><geometry><sphere radius="0.05"/></geometry></visual></link>
  <link name="b"/>
  <joint name="ab" type="fixed"><parent link="a"/><child link="b"/><origin xyz="0 0 0.1" rpy="0 0 0"/></joint>
</robot>
