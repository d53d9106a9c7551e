<?xml version="1.0" encoding="UTF-8"?>
<!-- Three lanes: the ego in the middle lane (1) at 100 m merges left (lane 2) before a stopped car
     and a bicycle 100 m ahead; four humans in lane 2 at 3 m/s, the lead 8 m behind the ego; two
     background cars (no role, not in the game) in the right lane (0).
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
    <vType id="background_type" vClass="passenger" length="5.00" width="1.80" minGap="2.50" accel="2.0" decel="3.0"
           maxSpeed="13.89" carFollowModel="IDM" laneChangeModel="SL2015" lcStrategic="-1" lcSpeedGain="0"
           lcKeepRight="0" color="0.6,0.6,0.6"/>
    <route id="r" edges="road"/>
    <vehicle id="stopped" type="stopped_car_type" route="r" depart="0" departLane="1" departPos="205.00"
             departSpeed="0">
        <stop lane="road_1" endPos="205.00" duration="100000" parking="false"/>
    </vehicle>
    <vehicle id="bicycle" type="bicycle_type" route="r" depart="0" departLane="1" departPos="207.60"
             departSpeed="0">
        <stop lane="road_1" endPos="207.60" duration="100000" parking="false"/>
    </vehicle>
    <vehicle id="ego" type="ego_type" route="r" depart="0" departLane="1" departPos="100.00" departSpeed="0"/>
    <vehicle id="h0" type="human_type" route="r" depart="0" departLane="2" departPos="92.00" departSpeed="3.00"/>
    <vehicle id="h1" type="human_type" route="r" depart="0" departLane="2" departPos="79.50" departSpeed="3.00"/>
    <vehicle id="h2" type="human_type" route="r" depart="0" departLane="2" departPos="67.00" departSpeed="3.00"/>
    <vehicle id="h3" type="human_type" route="r" depart="0" departLane="2" departPos="54.50" departSpeed="3.00"/>
    <vehicle id="bg0" type="background_type" route="r" depart="0" departLane="0" departPos="120.00" departSpeed="4.00"/>
    <vehicle id="bg1" type="background_type" route="r" depart="0" departLane="0" departPos="60.00" departSpeed="4.00"/>
</routes>
