<?xml version="1.0" encoding="UTF-8"?>
<!-- Two humans who are both the ego's opponents (Table I, two opponents), for two_opponents.sumocfg.
     Roles come from the vType param qlk.role (ego | human | obstacle); see README.md.
     Ego front bumper at 100 m on lane 0 at rest; stopped car rear bumper 100 m ahead (200 m),
     bicycle just in front of it. Humans on lane 1 at 3 m/s, one on each side of the ego's merge
     point: the lead h0's front bumper 3-7 m ahead of the ego's (departPos 105 m, shifted per seed
     by -2..2 m: qlk.leadShiftMin/Max), h1 behind it at a seeded gap of 8-14 m (its front 6-16 m
     behind the ego's), a gap the 5 m ego fits in. Both start in the planner's 40 m window, one
     ahead and one behind the ego, so the opponent rule takes both from the first decision on. -->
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
    <route id="r" edges="road"/>
    <vehicle id="stopped" type="stopped_car_type" route="r" depart="0" departLane="0" departPos="205.00"
             departSpeed="0">
        <stop lane="road_0" endPos="205.00" duration="100000" parking="false"/>
    </vehicle>
    <vehicle id="bicycle" type="bicycle_type" route="r" depart="0" departLane="0" departPos="207.60"
             departSpeed="0">
        <stop lane="road_0" endPos="207.60" duration="100000" parking="false"/>
    </vehicle>
    <vehicle id="ego" type="ego_type" route="r" depart="0" departLane="0" departPos="100.00" departSpeed="0"/>
    <vehicle id="h0" type="human_type" route="r" depart="0" departLane="1" departPos="105.00" departSpeed="3.00">
        <param key="qlk.leadShiftMin" value="-2.0"/>
        <param key="qlk.leadShiftMax" value="2.0"/>
    </vehicle>
    <vehicle id="h1" type="human_type" route="r" depart="0" departLane="1" departPos="89.00" departSpeed="3.00">
        <param key="qlk.gapMin" value="8.0"/>
        <param key="qlk.gapMax" value="14.0"/>
    </vehicle>
</routes>
