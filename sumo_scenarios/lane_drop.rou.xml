<?xml version="1.0" encoding="UTF-8"?>
<!-- Roadworks close the right lane: it ends at 250 m (node "works"), where the road narrows
     to one lane. The ego on the right lane at 150 m must merge left before the lane ends,
     100 m ahead; five humans in the left lane at 3 m/s, the lead 8 m behind the ego. No
     obstacle vehicle: the lane end is the reason to merge.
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
    <route id="r" edges="before after"/>
    <vehicle id="ego" type="ego_type" route="r" depart="0" departLane="0" departPos="150.00" departSpeed="0"/>
    <vehicle id="h0" type="human_type" route="r" depart="0" departLane="1" departPos="142.00" departSpeed="3.00"/>
    <vehicle id="h1" type="human_type" route="r" depart="0" departLane="1" departPos="129.50" departSpeed="3.00"/>
    <vehicle id="h2" type="human_type" route="r" depart="0" departLane="1" departPos="117.00" departSpeed="3.00"/>
    <vehicle id="h3" type="human_type" route="r" depart="0" departLane="1" departPos="104.50" departSpeed="3.00"/>
    <vehicle id="h4" type="human_type" route="r" depart="0" departLane="1" departPos="92.00" departSpeed="3.00"/>
</routes>
