<?xml version="1.0" encoding="UTF-8"?>
<!-- For main_street.osm imported with the web wizard's netconvert options (sidewalks on
     lane 0, so the car lanes are 1 and 2): the ego on way 100's right car lane, a stopped
     car 60 m into way 102 (after a bend), three humans beside the ego at 3 m/s, and
     traffic without a role from the side street every 6 s. -->
<routes><vType id="ego_type" vClass="passenger" length="5.00" width="1.80" minGap="0.50" accel="3.0" decel="5.0"
           emergencyDecel="8.0" maxSpeed="13.89" speedDev="0" sigma="0" laneChangeModel="SL2015"
           maxSpeedLat="2.5" lcAccelLat="20.0" latAlignment="center" color="1,0,0">
        <param key="qlk.role" value="ego"/>
    </vType><vType id="human_type" vClass="passenger" length="5.00" width="1.80" minGap="2.50" accel="2.0" decel="3.0"
           emergencyDecel="6.0" maxSpeed="13.89" speedDev="0" carFollowModel="IDM" tau="0.5" delta="4"
           laneChangeModel="SL2015" lcCooperative="0" lcCooperativeSpeed="0" lcSpeedGain="0"
           lcKeepRight="0" lcStrategic="-1" maxSpeedLat="1.0" color="0,0.6,1">
        <param key="qlk.role" value="human"/>
        <param key="qlk.targetSpeedMin" value="3.0"/>
        <param key="qlk.targetSpeedMax" value="6.0"/>
        <param key="qlk.gapMin" value="5.0"/>
        <param key="qlk.gapMax" value="10.0"/>
    </vType><vType id="stopped_car_type" vClass="passenger" length="5.00" width="1.80" minGap="0.50" speedDev="0"
           color="0.5,0.5,0.5">
        <param key="qlk.role" value="obstacle"/>
    </vType><vType id="bicycle_type" vClass="bicycle" length="1.60" width="0.65" minGap="0.50" speedDev="0"
           color="1,1,0">
        <param key="qlk.role" value="obstacle"/>
    </vType>
<vType id="bg" vClass="passenger" length="4.5" width="1.8" minGap="2.5" accel="2.0" decel="3.0" maxSpeed="13.89" carFollowModel="IDM" tau="1.0" laneChangeModel="SL2015"/>
<route id="r" edges="100 102"/><route id="o" edges="102"/><route id="s" edges="200 102"/>
<vehicle id="stopped" type="stopped_car_type" route="o" depart="0" departLane="1" departPos="60.00" departSpeed="0"><stop lane="102_1" endPos="60.00" duration="100000" parking="false"/></vehicle>
<vehicle id="ego" type="ego_type" route="r" depart="0" departLane="1" departPos="200.00" departSpeed="0"/>
<vehicle id="h0" type="human_type" route="r" depart="0" departLane="2" departPos="192.00" departSpeed="3.00"/>
<vehicle id="h1" type="human_type" route="r" depart="0" departLane="2" departPos="179.50" departSpeed="3.00"/>
<vehicle id="h2" type="human_type" route="r" depart="0" departLane="2" departPos="167.00" departSpeed="3.00"/>
<flow id="side" type="bg" route="s" begin="0" end="60" period="6" departSpeed="max"/>
</routes>