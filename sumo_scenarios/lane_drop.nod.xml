<?xml version="1.0" encoding="UTF-8"?>
<!-- Lane drop: the road narrows from two lanes to one at node "works" (250 m). -->
<nodes xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/nodes_file.xsd">
    <node id="start" x="0.00" y="0.00" type="dead_end"/>
    <node id="works" x="250.00" y="0.00" type="priority"/>
    <node id="end" x="450.00" y="0.00" type="dead_end"/>
</nodes>
