<?xml version="1.0" encoding="UTF-8"?>
<!-- One edge, two 3.5 m lanes: lane 0 (right) = ego lane, lane 1 (left) = target lane.
     The shape is a gentle left arc of radius 1000 m and length 420 m; speed limit 13.89 m/s. -->
<edges xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/edges_file.xsd">
    <edge id="road" from="start" to="end" numLanes="2" speed="13.89" width="3.50" spreadType="center"
          shape="0.00,0.00 10.00,0.05 20.00,0.20 30.00,0.45 39.99,0.80 49.98,1.25 59.96,1.80 69.94,2.45 79.91,3.20 89.88,4.05 99.83,5.00 109.78,6.04 119.71,7.19 129.63,8.44 139.54,9.78 149.44,11.23 159.32,12.77 169.18,14.42 179.03,16.16 188.86,18.00 198.67,19.93 208.46,21.97 218.23,24.10 227.98,26.33 237.70,28.66 247.40,31.09 257.08,33.61 266.73,36.23 276.36,38.94 285.95,41.76 295.52,44.66 305.06,47.67 314.57,50.76 324.04,53.96 333.49,57.25 342.90,60.63 352.27,64.10 361.62,67.67 370.92,71.34 380.19,75.09 389.42,78.94 398.61,82.88 407.76,86.91"/>
</edges>
