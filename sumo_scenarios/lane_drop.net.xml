<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-18T02:17:46.560478+00:00 by Eclipse SUMO netconvert 1.28.0
<netconvertConfiguration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/netconvertConfiguration.xsd">

    <input>
        <node-files value="lane_drop.nod.xml"/>
        <edge-files value="lane_drop.edg.xml"/>
        <connection-files value="lane_drop.con.xml"/>
    </input>

    <output>
        <output-file value="lane_drop.net.xml"/>
    </output>

    <processing>
        <offset.disable-normalization value="true"/>
    </processing>

    <junctions>
        <no-turnarounds value="true"/>
    </junctions>

    <report>
        <no-warnings value="true"/>
    </report>

</netconvertConfiguration>
-->

<net version="1.20" junctionCornerDetail="5" limitTurnSpeed="5.50" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/net_file.xsd">

    <location netOffset="0.00,0.00" convBoundary="0.00,0.00,450.00,0.00" origBoundary="0.00,0.00,450.00,0.00" projParameter="!"/>

    <edge id=":works_0" function="internal">
        <lane id=":works_0_0" index="0" speed="13.89" length="8.00" width="3.50" shape="246.00,-1.75 254.00,-1.75"/>
    </edge>

    <edge id="after" from="works" to="end" priority="-1">
        <lane id="after_0" index="0" speed="13.89" length="196.00" width="3.50" shape="254.00,-1.75 450.00,-1.75"/>
    </edge>
    <edge id="before" from="start" to="works" priority="-1">
        <lane id="before_0" index="0" speed="13.89" length="246.00" width="3.50" shape="0.00,-5.25 246.00,-5.25"/>
        <lane id="before_1" index="1" speed="13.89" length="246.00" width="3.50" shape="0.00,-1.75 246.00,-1.75"/>
    </edge>

    <junction id="end" type="dead_end" x="450.00" y="0.00" incLanes="after_0" intLanes="" shape="450.00,-3.50 450.00,0.00"/>
    <junction id="start" type="dead_end" x="0.00" y="0.00" incLanes="" intLanes="" shape="0.00,0.00 0.00,-7.00"/>
    <junction id="works" type="priority" x="250.00" y="0.00" incLanes="before_0 before_1" intLanes=":works_0_0" shape="254.00,0.00 254.00,-3.50 250.96,-4.41 249.04,-6.09 247.81,-6.74 246.00,-7.00 246.00,0.00">
        <request index="0" response="0" foes="0" cont="0"/>
    </junction>

    <connection from="before" to="after" fromLane="1" toLane="0" via=":works_0_0" dir="s" state="M"/>

    <connection from=":works_0" to="after" fromLane="0" toLane="0" dir="s" state="M"/>

</net>
