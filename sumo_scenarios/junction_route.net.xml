<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-18T02:17:48.497156+00:00 by Eclipse SUMO netconvert 1.28.0
<netconvertConfiguration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/netconvertConfiguration.xsd">

    <input>
        <node-files value="junction_route.nod.xml"/>
        <edge-files value="junction_route.edg.xml"/>
    </input>

    <output>
        <output-file value="junction_route.net.xml"/>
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

    <location netOffset="0.00,0.00" convBoundary="0.00,-60.00,560.00,80.00" origBoundary="0.00,-60.00,560.00,80.00" projParameter="!"/>

    <edge id=":j_0" function="internal">
        <lane id=":j_0_0" index="0" speed="6.69" length="8.98" width="3.50" shape="331.60,49.12 331.92,51.66 332.88,53.54 334.47,54.76 336.70,55.31"/>
    </edge>
    <edge id=":j_1" function="internal">
        <lane id=":j_1_0" index="0" speed="13.89" length="11.12" width="3.50" shape="326.02,53.59 329.14,54.35 331.31,54.77 333.50,55.03 336.70,55.31"/>
        <lane id=":j_1_1" index="1" speed="13.89" length="11.12" width="3.50" shape="325.17,56.99 328.45,57.78 330.73,58.23 333.03,58.50 336.40,58.80"/>
    </edge>
    <edge id=":n1_0" function="internal">
        <lane id=":n1_0_0" index="0" speed="13.89" length="0.35" width="3.50" shape="150.00,-5.25 150.16,-5.25 150.26,-5.25 150.37,-5.24 150.52,-5.22"/>
        <lane id=":n1_0_1" index="1" speed="13.89" length="0.35" width="3.50" shape="150.00,-1.75 150.05,-1.75 150.09,-1.75 150.12,-1.75 150.17,-1.74"/>
    </edge>
    <edge id=":n2_0" function="internal">
        <lane id=":n2_0_0" index="0" speed="13.89" length="1.45" width="3.50" shape="252.05,34.95 252.22,35.08 252.35,35.16 252.49,35.21 252.70,35.26"/>
        <lane id=":n2_0_1" index="1" speed="9.17" length="1.45" width="3.50" shape="249.91,37.72 250.43,38.11 250.81,38.34 251.22,38.49 251.85,38.66"/>
    </edge>

    <edge id="a" from="n0" to="n1" priority="3">
        <lane id="a_0" index="0" speed="13.89" length="150.00" width="3.50" shape="0.00,-5.25 150.00,-5.25"/>
        <lane id="a_1" index="1" speed="13.89" length="150.00" width="3.50" shape="0.00,-1.75 150.00,-1.75"/>
    </edge>
    <edge id="b" from="n1" to="n2" priority="3" shape="150.00,0.00 180.00,3.00 205.00,10.00 228.00,23.00 250.00,40.00">
        <lane id="b_0" index="0" speed="13.89" length="110.83" width="3.50" shape="150.52,-5.22 180.98,-2.18 207.03,5.12 230.91,18.62 252.05,34.95"/>
        <lane id="b_1" index="1" speed="13.89" length="110.83" width="3.50" shape="150.17,-1.74 180.33,1.27 205.68,8.37 228.97,21.54 249.91,37.72"/>
    </edge>
    <edge id="c" from="n2" to="j" priority="3">
        <lane id="c_0" index="0" speed="13.89" length="75.58" width="3.50" shape="252.70,35.26 326.02,53.59"/>
        <lane id="c_1" index="1" speed="13.89" length="75.58" width="3.50" shape="251.85,38.66 325.17,56.99"/>
    </edge>
    <edge id="d" from="j" to="n4" priority="3">
        <lane id="d_0" index="0" speed="13.89" length="224.60" width="3.50" shape="336.70,55.31 560.45,74.77"/>
        <lane id="d_1" index="1" speed="13.89" length="224.60" width="3.50" shape="336.40,58.80 560.15,78.26"/>
    </edge>
    <edge id="side" from="side0" to="j" priority="1">
        <lane id="side_0" index="0" speed="8.33" length="109.12" width="3.20" shape="331.60,-60.00 331.60,49.12"/>
    </edge>

    <junction id="j" type="priority" x="330.00" y="60.00" incLanes="side_0 c_0 c_1" intLanes=":j_0_0 :j_1_0 :j_1_1" shape="336.25,60.54 336.85,53.57 334.82,52.93 334.11,52.30 333.61,51.45 333.30,50.39 333.20,49.12 330.00,49.12 329.60,51.06 329.11,51.65 328.42,51.98 327.53,52.07 326.44,51.90 324.74,58.69 327.16,59.28 328.95,59.68 330.44,59.96 331.94,60.15 333.77,60.33">
        <request index="0" response="110" foes="110" cont="0"/>
        <request index="1" response="000" foes="001" cont="0"/>
        <request index="2" response="000" foes="001" cont="0"/>
    </junction>
    <junction id="n0" type="dead_end" x="0.00" y="0.00" incLanes="" intLanes="" shape="0.00,0.00 0.00,-7.00"/>
    <junction id="n1" type="priority" x="150.00" y="0.00" incLanes="a_0 a_1" intLanes=":n1_0_0 :n1_0_1" shape="150.00,0.00 150.70,-6.97 150.44,-6.99 150.35,-7.00 150.26,-7.00 150.00,-7.00">
        <request index="0" response="00" foes="00" cont="0"/>
        <request index="1" response="00" foes="00" cont="0"/>
    </junction>
    <junction id="n2" type="priority" x="250.00" y="40.00" incLanes="b_0 b_1" intLanes=":n2_0_0 :n2_0_1" shape="251.42,40.36 253.12,33.56 248.84,39.10 249.70,39.74 250.03,39.93 250.39,40.07 250.83,40.20">
        <request index="0" response="00" foes="00" cont="0"/>
        <request index="1" response="00" foes="00" cont="0"/>
    </junction>
    <junction id="n4" type="dead_end" x="560.00" y="80.00" incLanes="d_0 d_1" intLanes="" shape="560.61,73.03 560.00,80.00"/>
    <junction id="side0" type="dead_end" x="330.00" y="-60.00" incLanes="" intLanes="" shape="330.00,-60.00 333.20,-60.00"/>

    <connection from="a" to="b" fromLane="0" toLane="0" via=":n1_0_0" dir="s" state="M"/>
    <connection from="a" to="b" fromLane="1" toLane="1" via=":n1_0_1" dir="s" state="M"/>
    <connection from="b" to="c" fromLane="0" toLane="0" via=":n2_0_0" dir="s" state="M"/>
    <connection from="b" to="c" fromLane="1" toLane="1" via=":n2_0_1" dir="s" state="M"/>
    <connection from="c" to="d" fromLane="0" toLane="0" via=":j_1_0" dir="s" state="M"/>
    <connection from="c" to="d" fromLane="1" toLane="1" via=":j_1_1" dir="s" state="M"/>
    <connection from="side" to="d" fromLane="0" toLane="0" via=":j_0_0" dir="r" state="m"/>

    <connection from=":j_0" to="d" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":j_1" to="d" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":j_1" to="d" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":n1_0" to="b" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":n1_0" to="b" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":n2_0" to="c" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":n2_0" to="c" fromLane="1" toLane="1" dir="s" state="M"/>

</net>
