<?xml version="1.0" encoding="UTF-8"?>
<!-- A route over four edges (a, b, c, d): straight, a left bend, into a priority junction
     with a side road, out of it. The ego on a_0 at 100 m; a stopped car and a bicycle in
     its lane 60 m into the bend (b_0), about 110 m ahead along the route; four humans on
     a_1 at 3 m/s, the lead 8 m behind the ego.
     Roles come from the vType param qlk.role (ego | human | obstacle); see README.md. -->
<routes xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/routes_file.xsd">
    <vType id="ego_type" vClass="passenger" length="5.00" width="1.80" minGap="0.50" accel="3.0" decel="5.0"
           emergencyDecel="8.0" maxSpeed="13.89" speedDev="0" sigma="0" laneChangeModel="SL2015"
           maxSpeedLat="2.5" lcAccelLat="20.0" latAlignment="center" color="1,0,0">
        <param key="qlk.role" value="ego"/>
    </vType>
    <vType id="human_type" vClass="passenger" length="5.00" width="1.80" minGap="2.50" accel="2.0" decel="3.0"
           emergencyDecel="6.0" maxSpeed="13.89" speedDev="0" carFollowModel="IDM" tau="0.5" delta="4"
           laneChangeModel="SL2015" lcCooperative="0" lcCooperativeSpeed="0" lcSpeedGain="0"
           lcKeepRight="0" lcStrategic="-1" maxSpeedLat="1.0" color="0,0.6,1">
        <param key="qlk.role" value="human"/>
        <param key="qlk.targetSpeedMin" value="3.0"/>
        <param key="qlk.targetSpeedMax" value="6.0"/>
        <param key="qlk.gapMin" value="5.0"/>
        <param key="qlk.gapMax" value="10.0"/>
    </vType>
    <vType id="stopped_car_type" vClass="passenger" length="5.00" width="1.80" minGap="0.50" speedDev="0"
           color="0.5,0.5,0.5">
        <param key="qlk.role" value="obstacle"/>
    </vType>
    <vType id="bicycle_type" vClass="bicycle" length="1.60" width="0.65" minGap="0.50" speedDev="0"
           color="1,1,0">
        <param key="qlk.role" value="obstacle"/>
    </vType>
    <route id="r" edges="a b c d"/>
    <route id="rb" edges="b c d"/>
    <vehicle id="stopped" type="stopped_car_type" route="rb" depart="0" departLane="0" departPos="60.00"
             departSpeed="0">
        <stop lane="b_0" endPos="60.00" duration="100000" parking="false"/>
    </vehicle>
    <vehicle id="bicycle" type="bicycle_type" route="rb" depart="0" departLane="0" departPos="62.60"
             departSpeed="0">
        <stop lane="b_0" endPos="62.60" duration="100000" parking="false"/>
    </vehicle>
    <vehicle id="ego" type="ego_type" route="r" depart="0" departLane="0" departPos="100.00" departSpeed="0"/>
    <vehicle id="h0" type="human_type" route="r" depart="0" departLane="1" departPos="92.00" departSpeed="3.00"/>
    <vehicle id="h1" type="human_type" route="r" depart="0" departLane="1" departPos="79.50" departSpeed="3.00"/>
    <vehicle id="h2" type="human_type" route="r" depart="0" departLane="1" departPos="67.00" departSpeed="3.00"/>
    <vehicle id="h3" type="human_type" route="r" depart="0" departLane="1" departPos="54.50" departSpeed="3.00"/>
</routes>
