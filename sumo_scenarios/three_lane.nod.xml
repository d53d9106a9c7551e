<?xml version="1.0" encoding="UTF-8"?>
<!-- Three-lane road: start and end node of the paper road's 420 m arc (radius 1000 m). -->
<nodes xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/nodes_file.xsd">
    <node id="start" x="0.00" y="0.00" type="dead_end"/>
    <node id="end" x="407.76" y="86.91" type="dead_end"/>
</nodes>
