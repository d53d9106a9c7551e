<?xml version="1.0" encoding="UTF-8"?>
<!-- Fault injection (issue 9, qlk.fault=brake): the platoon_beside layout; every human brakes hard (6 m/s^2, 2 s) once, when it is ahead of the crossing ego.
     Four humans beside and ahead of the ego, for platoon_beside.sumocfg.
     Roles come from the vType param qlk.role (ego | human | obstacle); see README.md.
     Ego front bumper at 100 m on lane 0 at rest; stopped car rear bumper 100 m ahead (200 m),
     bicycle just in front of it. Humans on lane 1: the lead h0 level with the ego (departPos
     100 m, shifted per seed by 0..6 m forward: qlk.leadShiftMin/Max), h1..h3 behind it at
     seeded gaps of 5-10 m; target speeds 4-7 m/s; each starts at its target speed capped by
     its leader's start speed (qlk.departSpeed=target; the departSpeed of 3 m/s and the
     departPos spacing only serve the insertion step). -->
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
        <param key="qlk.fault" value="brake"/>
        <param key="qlk.targetSpeedMin" value="4.0"/>
        <param key="qlk.targetSpeedMax" value="7.0"/>
        <param key="qlk.gapMin" value="5.0"/>
        <param key="qlk.gapMax" value="10.0"/>
        <param key="qlk.departSpeed" value="target"/>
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
    <vehicle id="h0" type="human_type" route="r" depart="0" departLane="1" departPos="100.00" departSpeed="3.00">
        <param key="qlk.leadShiftMin" value="0.0"/>
        <param key="qlk.leadShiftMax" value="6.0"/>
    </vehicle>
    <vehicle id="h1" type="human_type" route="r" depart="0" departLane="1" departPos="87.50" departSpeed="3.00"/>
    <vehicle id="h2" type="human_type" route="r" depart="0" departLane="1" departPos="75.00" departSpeed="3.00"/>
    <vehicle id="h3" type="human_type" route="r" depart="0" departLane="1" departPos="62.50" departSpeed="3.00"/>
</routes>
