<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-15 05:55:59 by Eclipse SUMO netconvert Version 1.15.0
<configuration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/netconvertConfiguration.xsd">

    <input>
        <node-files value="geo.nod.xml"/>
        <edge-files value="geo.edg.xml"/>
    </input>

    <output>
        <output-file value="geo.net.xml"/>
    </output>

    <projection>
        <proj.utm value="true"/>
    </projection>

</configuration>
-->

<net version="1.9" junctionCornerDetail="5" limitTurnSpeed="5.50" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/net_file.xsd">

    <location netOffset="-691184.23,-5335055.29" convBoundary="0.00,0.00,431.42,459.48" origBoundary="11.570000,48.140000,11.576000,48.144000" projParameter="+proj=utm +zone=32 +ellps=WGS84 +datum=WGS84 +units=m +no_defs"/>

    <edge id=":NE_0" function="internal">
        <lane id=":NE_0_0" index="0" speed="3.65" length="4.67" shape="432.58,458.39 432.82,459.81 432.51,460.65 431.65,460.91 430.25,460.58"/>
    </edge>
    <edge id=":SW_0" function="internal">
        <lane id=":SW_0_0" index="0" speed="3.65" length="4.67" shape="-1.17,1.10 -1.40,-0.33 -1.10,-1.17 -0.24,-1.42 1.17,-1.10"/>
    </edge>

    <edge id="down" from="NE" to="SW" priority="-1">
        <lane id="down_0" index="0" speed="13.89" length="630.27" shape="430.25,460.58 -1.17,1.10"/>
    </edge>
    <edge id="up" from="SW" to="NE" priority="-1">
        <lane id="up_0" index="0" speed="13.89" length="630.27" shape="1.17,-1.10 432.58,458.39"/>
    </edge>

    <junction id="NE" type="priority" x="431.42" y="459.48" incLanes="up_0" intLanes=":NE_0_0" shape="431.42,459.48 433.75,457.29 431.42,459.48">
        <request index="0" response="0" foes="0" cont="0"/>
    </junction>
    <junction id="SW" type="priority" x="0.00" y="0.00" incLanes="down_0" intLanes=":SW_0_0" shape="0.00,0.00 -2.33,2.19 0.00,0.00">
        <request index="0" response="0" foes="0" cont="0"/>
    </junction>

    <connection from="down" to="up" fromLane="0" toLane="0" via=":SW_0_0" dir="t" state="M"/>
    <connection from="up" to="down" fromLane="0" toLane="0" via=":NE_0_0" dir="t" state="M"/>

    <connection from=":NE_0" to="down" fromLane="0" toLane="0" dir="t" state="M"/>
    <connection from=":SW_0" to="up" fromLane="0" toLane="0" dir="t" state="M"/>

</net>
