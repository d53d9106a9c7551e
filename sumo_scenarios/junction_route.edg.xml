<?xml version="1.0" encoding="UTF-8"?>
<!-- Two 3.5 m lanes on the route's edges (a straight, b a left bend, c into the junction j,
     d out of it), one lane on the side road; 13.89 m/s, the side road yields (priority). -->
<edges xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/edges_file.xsd">
    <edge id="a" from="n0" to="n1" numLanes="2" speed="13.89" width="3.50" priority="3"/>
    <edge id="b" from="n1" to="n2" numLanes="2" speed="13.89" width="3.50" priority="3"
          shape="150.00,0.00 180.00,3.00 205.00,10.00 228.00,23.00 250.00,40.00"/>
    <edge id="c" from="n2" to="j" numLanes="2" speed="13.89" width="3.50" priority="3"/>
    <edge id="d" from="j" to="n4" numLanes="2" speed="13.89" width="3.50" priority="3"/>
    <edge id="side" from="side0" to="j" numLanes="1" speed="8.33" width="3.20" priority="1"/>
</edges>
