<?xml version="1.0" encoding="UTF-8"?>
<!-- On-ramp at 50 km/h: the ego has come down the ramp and drives on the acceleration lane
     (acc_0, 8 m/s at 20 m), which ends about 250 m on (node e); it must merge left into the main
     road's right lane. Six humans on that lane (hw_in_0, then acc_1, hw_out_0) come up from
     behind at 11-13 m/s, 15-25 m apart. No obstacle vehicle: the lane end is
     the reason to merge. Roles come from the vType param qlk.role; see README.md. -->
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
        <param key="qlk.targetSpeedMin" value="11.0"/>
        <param key="qlk.targetSpeedMax" value="13.0"/>
        <param key="qlk.gapMin" value="15.0"/>
        <param key="qlk.gapMax" value="25.0"/>
        <param key="qlk.departSpeed" value="target"/>
    </vType>
    <route id="merge" edges="acc hw_out"/>
    <route id="main" edges="hw_in acc hw_out"/>
    <vehicle id="ego" type="ego_type" route="merge" depart="0" departLane="0" departPos="20.00" departSpeed="8"/>
    <vehicle id="h0" type="human_type" route="main" depart="0" departLane="0" departPos="350.00" departSpeed="11.00"/>
    <vehicle id="h1" type="human_type" route="main" depart="0" departLane="0" departPos="320.00" departSpeed="11.00"/>
    <vehicle id="h2" type="human_type" route="main" depart="0" departLane="0" departPos="290.00" departSpeed="11.00"/>
    <vehicle id="h3" type="human_type" route="main" depart="0" departLane="0" departPos="260.00" departSpeed="11.00"/>
    <vehicle id="h4" type="human_type" route="main" depart="0" departLane="0" departPos="230.00" departSpeed="11.00"/>
    <vehicle id="h5" type="human_type" route="main" depart="0" departLane="0" departPos="200.00" departSpeed="11.00"/>
</routes>
