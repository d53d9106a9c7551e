<?xml version="1.0" encoding="UTF-8"?>
<!-- A stream faster than the paper's beside the ego, for fast_stream.sumocfg (issue 33: the
     road's own speeds). Roles come from the vType param qlk.role; see README.md.
     Paper road (limit 13.89 m/s). Ego front bumper at 60 m on lane 0 at rest; stopped car
     rear bumper 140 m ahead (200 m), bicycle just in front of it. Five humans on lane 1:
     the lead h0 at departPos 120 m (60 m ahead of the ego, shifted per seed by -4..4 m), h1..h4
     behind it at seeded gaps of 12-20 m (1-2 s of headway); target speeds 9-12 m/s, each
     starting at its target speed capped by its leader's (qlk.departSpeed=target). -->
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
        <param key="qlk.targetSpeedMin" value="9.0"/>
        <param key="qlk.targetSpeedMax" value="12.0"/>
        <param key="qlk.gapMin" value="12.0"/>
        <param key="qlk.gapMax" value="20.0"/>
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
    <vehicle id="ego" type="ego_type" route="r" depart="0" departLane="0" departPos="60.00" departSpeed="0"/>
        <vehicle id="h0" type="human_type" route="r" depart="0" departLane="1" departPos="120.00" departSpeed="3.00">
        <param key="qlk.leadShiftMin" value="-4.0"/>
        <param key="qlk.leadShiftMax" value="4.0"/>
    </vehicle>
    <vehicle id="h1" type="human_type" route="r" depart="0" departLane="1" departPos="102.00" departSpeed="3.00"/>
    <vehicle id="h2" type="human_type" route="r" depart="0" departLane="1" departPos="84.00" departSpeed="3.00"/>
    <vehicle id="h3" type="human_type" route="r" depart="0" departLane="1" departPos="66.00" departSpeed="3.00"/>
    <vehicle id="h4" type="human_type" route="r" depart="0" departLane="1" departPos="48.00" departSpeed="3.00"/>
</routes>
