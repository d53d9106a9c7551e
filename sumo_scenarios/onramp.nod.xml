<?xml version="1.0" encoding="UTF-8"?>
<!-- On-ramp: a two-lane main road (hw0 -> m -> e -> hw1) that a one-lane ramp joins at m; an
     acceleration lane runs from m to e, where it ends. -->
<nodes xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/nodes_file.xsd">
    <node id="hw0" x="-400.00" y="0.00" type="dead_end"/>
    <node id="r0" x="-200.00" y="-60.00" type="dead_end"/>
    <node id="m" x="0.00" y="0.00" type="priority"/>
    <node id="e" x="250.00" y="0.00" type="priority"/>
    <node id="hw1" x="800.00" y="0.00" type="dead_end"/>
</nodes>
