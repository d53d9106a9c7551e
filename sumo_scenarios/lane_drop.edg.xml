<?xml version="1.0" encoding="UTF-8"?>
<!-- Two 3.5 m lanes before the works, one after (its left lane continues); 13.89 m/s. -->
<edges xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/edges_file.xsd">
    <edge id="before" from="start" to="works" numLanes="2" speed="13.89" width="3.50"/>
    <edge id="after" from="works" to="end" numLanes="1" speed="13.89" width="3.50"/>
</edges>
