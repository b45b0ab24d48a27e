<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-15 16:44:39 by Eclipse SUMO netconvert Version 1.15.0
<configuration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/netconvertConfiguration.xsd">

    <input>
        <node-files value="highway.nod.xml"/>
        <edge-files value="highway.edg.xml"/>
    </input>

    <output>
        <output-file value="highway.net.xml"/>
    </output>

    <processing>
        <offset.disable-normalization value="true"/>
    </processing>

    <junctions>
        <no-turnarounds value="true"/>
    </junctions>

    <report>
        <no-warnings value="true"/>
    </report>

</configuration>
-->

<net version="1.9" junctionCornerDetail="5" limitTurnSpeed="5.50" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/net_file.xsd">

    <location netOffset="0.00,0.00" convBoundary="0.00,0.00,2000.00,0.00" origBoundary="0.00,0.00,2000.00,0.00" projParameter="!"/>

    <edge id="EW" from="E" to="W" priority="-1">
        <lane id="EW_0" index="0" speed="33.33" length="2000.00" shape="2000.00,4.80 0.00,4.80"/>
        <lane id="EW_1" index="1" speed="33.33" length="2000.00" shape="2000.00,1.60 0.00,1.60"/>
    </edge>
    <edge id="WE" from="W" to="E" priority="-1">
        <lane id="WE_0" index="0" speed="33.33" length="2000.00" shape="0.00,-4.80 2000.00,-4.80"/>
        <lane id="WE_1" index="1" speed="33.33" length="2000.00" shape="0.00,-1.60 2000.00,-1.60"/>
    </edge>

    <junction id="E" type="dead_end" x="2000.00" y="0.00" incLanes="WE_0 WE_1" intLanes="" shape="2000.00,0.00 2000.00,-6.40 2000.00,0.00"/>
    <junction id="W" type="dead_end" x="0.00" y="0.00" incLanes="EW_0 EW_1" intLanes="" shape="0.00,0.00 0.00,6.40 0.00,0.00"/>

</net>
