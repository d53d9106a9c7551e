<?xml version="1.0" encoding="UTF-8"?>
<!-- The right lane (before_0) ends at the works: only the left lane goes on. -->
<connections xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/connections_file.xsd">
    <connection from="before" to="after" fromLane="1" toLane="0"/>
</connections>
