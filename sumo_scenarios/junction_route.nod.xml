<?xml version="1.0" encoding="UTF-8"?>
<!-- Four edges along the ego's route (a, b, c, d) and a side road joining at node "j". -->
<nodes xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/nodes_file.xsd">
    <node id="n0" x="0.00" y="0.00" type="dead_end"/>
    <node id="n1" x="150.00" y="0.00" type="priority"/>
    <node id="n2" x="250.00" y="40.00" type="priority"/>
    <node id="j" x="330.00" y="60.00" type="priority"/>
    <node id="n4" x="560.00" y="80.00" type="dead_end"/>
    <node id="side0" x="330.00" y="-60.00" type="dead_end"/>
</nodes>
