<robot name="r"><link name="palm"/><link name="a"/><link name="b"/>
<joint name="j1" type="revolute"><parent link="palm"/><child link="a"/><axis xyì="0 1 0"/><limit lower="-1" upper="2" effort="1" velocity="1"/></joint>
<joint name="j2" type="revolute"><parent link="a"/>ÃÃÃÃÃÃÃÃÃent link="b"/><child link="a"/><axis xyz="0 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>
