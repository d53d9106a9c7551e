<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-13T10:36:39.101351+00:00 by Eclipse SUMO netconvert 1.28.0
<netconvertConfiguration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/netconvertConfiguration.xsd">

    <input>
        <node-files value="road.nod.xml"/>
        <edge-files value="road.edg.xml"/>
    </input>

    <output>
        <output-file value="road.net.xml"/>
    </output>

    <processing>
        <offset.disable-normalization value="true"/>
    </processing>

    <junctions>
        <no-internal-links value="true"/>
        <no-turnarounds value="true"/>
    </junctions>

    <report>
        <no-warnings value="true"/>
    </report>

</netconvertConfiguration>
-->

<net version="1.20" junctionCornerDetail="5" limitTurnSpeed="5.50" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/net_file.xsd">

    <location netOffset="0.00,0.00" convBoundary="0.00,0.00,407.76,86.91" origBoundary="0.00,0.00,407.76,86.91" projParameter="!"/>

    <edge id="road" from="start" to="end" priority="-1" spreadType="center" shape="0.00,0.00 10.00,0.05 20.00,0.20 30.00,0.45 39.99,0.80 49.98,1.25 59.96,1.80 69.94,2.45 79.91,3.20 89.88,4.05 99.83,5.00 109.78,6.04 119.71,7.19 129.63,8.44 139.54,9.78 149.44,11.23 159.32,12.77 169.18,14.42 179.03,16.16 188.86,18.00 198.67,19.93 208.46,21.97 218.23,24.10 227.98,26.33 237.70,28.66 247.40,31.09 257.08,33.61 266.73,36.23 276.36,38.94 285.95,41.76 295.52,44.66 305.06,47.67 314.57,50.76 324.04,53.96 333.49,57.25 342.90,60.63 352.27,64.10 361.62,67.67 370.92,71.34 380.19,75.09 389.42,78.94 398.61,82.88 407.76,86.91">
        <lane id="road_0" index="0" speed="13.89" length="420.00" width="3.50" shape="0.01,-1.75 10.02,-1.70 20.03,-1.55 30.05,-1.30 40.06,-0.95 50.07,-0.50 60.07,0.05 70.06,0.70 80.05,1.46 90.04,2.31 100.00,3.26 109.97,4.30 119.92,5.45 129.86,6.70 139.78,8.05 149.70,9.50 159.60,11.04 169.48,12.70 179.34,14.44 189.19,16.28 199.02,18.21 208.82,20.26 218.61,22.39 228.38,24.63 238.12,26.96 247.83,29.39 257.53,31.92 267.20,34.54 276.84,37.26 286.45,40.08 296.04,42.99 305.59,46.00 315.12,49.10 324.61,52.30 334.07,55.60 343.50,58.99 352.89,62.46 362.25,66.04 371.57,69.71 380.86,73.47 390.10,77.33 399.31,81.28 408.47,85.31"/>
        <lane id="road_1" index="1" speed="13.89" length="420.00" width="3.50" shape="-0.01,1.75 9.98,1.80 19.97,1.95 29.95,2.20 39.92,2.55 49.89,3.00 59.85,3.55 69.82,4.20 79.77,4.94 89.72,5.79 99.66,6.74 109.59,7.78 119.50,8.93 129.40,10.18 139.30,11.51 149.18,12.96 159.04,14.50 168.88,16.14 178.72,17.88 188.53,19.72 198.32,21.65 208.10,23.68 217.85,25.81 227.58,28.03 237.28,30.36 246.97,32.79 256.63,35.30 266.26,37.92 275.88,40.62 285.45,43.44 295.00,46.33 304.53,49.34 314.02,52.42 323.47,55.62 332.91,58.90 342.30,62.27 351.65,65.74 360.99,69.30 370.27,72.97 379.52,76.71 388.74,80.55 397.91,84.48 407.05,88.51"/>
    </edge>

    <junction id="end" type="dead_end" x="407.76" y="86.91" incLanes="road_0 road_1" intLanes="" shape="409.17,83.71 406.35,90.11"/>
    <junction id="start" type="dead_end" x="0.00" y="0.00" incLanes="" intLanes="" shape="-0.02,3.50 0.02,-3.50"/>

</net>
