<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-18T02:32:42.386509+00:00 by Eclipse SUMO netconvert 1.28.0
<netconvertConfiguration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/netconvertConfiguration.xsd">

    <input>
        <node-files value="onramp.nod.xml"/>
        <edge-files value="onramp_50.edg.xml"/>
        <connection-files value="onramp.con.xml"/>
    </input>

    <output>
        <output-file value="onramp_50.net.xml"/>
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

    <location netOffset="0.00,0.00" convBoundary="-400.00,-60.00,800.00,0.00" origBoundary="-400.00,-60.00,800.00,0.00" projParameter="!"/>

    <edge id=":e_0" function="internal">
        <lane id=":e_0_0" index="0" speed="13.89" length="8.00" width="3.50" shape="246.00,-5.25 254.00,-5.25"/>
        <lane id=":e_0_1" index="1" speed="13.89" length="8.00" width="3.50" shape="246.00,-1.75 254.00,-1.75"/>
    </edge>
    <edge id=":m_0" function="internal">
        <lane id=":m_0_0" index="0" speed="12.50" length="3.20" width="3.50" shape="-31.49,-8.94 -30.55,-8.83 -29.90,-8.77 -29.25,-8.75 -28.30,-8.75"/>
    </edge>
    <edge id=":m_1" function="internal">
        <lane id=":m_1_0" index="0" speed="13.89" length="3.20" width="3.50" shape="-31.50,-5.25 -28.30,-5.25"/>
        <lane id=":m_1_1" index="1" speed="13.89" length="3.20" width="3.50" shape="-31.50,-1.75 -28.30,-1.75"/>
    </edge>

    <edge id="acc" from="m" to="e" priority="3">
        <lane id="acc_0" index="0" speed="13.89" length="274.30" width="3.50" shape="-28.30,-8.75 246.00,-8.75"/>
        <lane id="acc_1" index="1" speed="13.89" length="274.30" width="3.50" shape="-28.30,-5.25 246.00,-5.25"/>
        <lane id="acc_2" index="2" speed="13.89" length="274.30" width="3.50" shape="-28.30,-1.75 246.00,-1.75"/>
    </edge>
    <edge id="hw_in" from="hw0" to="m" priority="3">
        <lane id="hw_in_0" index="0" speed="13.89" length="368.50" width="3.50" shape="-400.00,-5.25 -31.50,-5.25"/>
        <lane id="hw_in_1" index="1" speed="13.89" length="368.50" width="3.50" shape="-400.00,-1.75 -31.50,-1.75"/>
    </edge>
    <edge id="hw_out" from="e" to="hw1" priority="3">
        <lane id="hw_out_0" index="0" speed="13.89" length="546.00" width="3.50" shape="254.00,-5.25 800.00,-5.25"/>
        <lane id="hw_out_1" index="1" speed="13.89" length="546.00" width="3.50" shape="254.00,-1.75 800.00,-1.75"/>
    </edge>
    <edge id="ramp" from="r0" to="m" priority="1" shape="-200.00,-60.00 -120.00,-30.00 -60.00,-10.50 0.00,-3.50">
        <lane id="ramp_0" index="0" speed="11.11" length="176.60" width="3.50" shape="-199.39,-61.64 -119.42,-31.65 -59.62,-12.22 -31.49,-8.94"/>
    </edge>

    <junction id="e" type="priority" x="250.00" y="0.00" incLanes="acc_0 acc_1 acc_2" intLanes=":e_0_0 :e_0_1" shape="254.00,0.00 254.00,-7.00 250.96,-7.91 249.04,-9.59 247.81,-10.24 246.00,-10.50 246.00,0.00">
        <request index="0" response="00" foes="00" cont="0"/>
        <request index="1" response="00" foes="00" cont="0"/>
    </junction>
    <junction id="hw0" type="dead_end" x="-400.00" y="0.00" incLanes="" intLanes="" shape="-400.00,0.00 -400.00,-7.00"/>
    <junction id="hw1" type="dead_end" x="800.00" y="0.00" incLanes="hw_out_0 hw_out_1" intLanes="" shape="800.00,-7.00 800.00,0.00"/>
    <junction id="m" type="priority" x="0.00" y="0.00" incLanes="ramp_0 hw_in_0 hw_in_1" intLanes=":m_0_0 :m_1_0 :m_1_1" shape="-28.30,0.00 -28.30,-10.50 -29.41,-10.51 -29.80,-10.52 -30.18,-10.55 -30.65,-10.60 -31.29,-10.67 -31.69,-7.20 -31.50,-7.00 -31.50,0.00">
        <request index="0" response="000" foes="000" cont="0"/>
        <request index="1" response="000" foes="000" cont="0"/>
        <request index="2" response="000" foes="000" cont="0"/>
    </junction>
    <junction id="r0" type="dead_end" x="-200.00" y="-60.00" incLanes="" intLanes="" shape="-200.00,-60.00 -198.77,-63.28"/>

    <connection from="acc" to="hw_out" fromLane="1" toLane="0" via=":e_0_0" dir="s" state="M"/>
    <connection from="acc" to="hw_out" fromLane="2" toLane="1" via=":e_0_1" dir="s" state="M"/>
    <connection from="hw_in" to="acc" fromLane="0" toLane="1" via=":m_1_0" dir="s" state="M"/>
    <connection from="hw_in" to="acc" fromLane="1" toLane="2" via=":m_1_1" dir="s" state="M"/>
    <connection from="ramp" to="acc" fromLane="0" toLane="0" via=":m_0_0" dir="s" state="M"/>

    <connection from=":e_0" to="hw_out" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":e_0" to="hw_out" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":m_0" to="acc" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":m_1" to="acc" fromLane="0" toLane="1" dir="s" state="M"/>
    <connection from=":m_1" to="acc" fromLane="1" toLane="2" dir="s" state="M"/>

</net>
