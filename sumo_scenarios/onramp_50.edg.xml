<?xml version="1.0" encoding="UTF-8"?>
<!-- The main road (50 km/h, 13.89 m/s): hw_in (two 3.5 m lanes), acc (three: lane 0 the acceleration
     lane, 250 m), hw_out (two); the ramp: one 3.5 m lane at 11.11 m/s. -->
<edges xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/edges_file.xsd">
    <edge id="hw_in" from="hw0" to="m" numLanes="2" speed="13.89" width="3.50" priority="3"/>
    <edge id="ramp" from="r0" to="m" numLanes="1" speed="11.11" width="3.50" priority="1"
          shape="-200.00,-60.00 -120.00,-30.00 -60.00,-10.50 0.00,-3.50"/>
    <edge id="acc" from="m" to="e" numLanes="3" speed="13.89" width="3.50" priority="3"/>
    <edge id="hw_out" from="e" to="hw1" numLanes="2" speed="13.89" width="3.50" priority="3"/>
</edges>
