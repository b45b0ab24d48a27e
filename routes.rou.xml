<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-24 01:49:42.297147 by randomTrips.py UNKNOWN
<configuration>
    <end value="200"/>
    <fringe-factor value="100"/>
    <net-file value="/tmp/autocast_long_route_ego/mw.net.xml"/>
    <period value="4.0"/>
    <seed value="1"/>
    <output-trip-file value="/tmp/autocast_long_route_ego/trips.xml"/>
    <validate value="True"/>
</configuration>
-->

<!-- generated on 2026-12-24 01:49:42 by Eclipse SUMO duarouter Version 1.15.0
<configuration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/duarouterConfiguration.xsd">

    <input>
        <net-file value="/tmp/autocast_long_route_ego/mw.net.xml"/>
        <route-files value="/tmp/autocast_long_route_ego/trips.xml"/>
    </input>

    <output>
        <output-file value="routes.rou.xml"/>
        <alternatives-output value="NUL"/>
    </output>

    <time>
        <begin value="0"/>
        <end value="200"/>
    </time>

    <report>
        <no-warnings value="true"/>
        <ignore-errors value="true"/>
        <no-step-log value="true"/>
    </report>

</configuration>
-->

<routes xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/routes_file.xsd">
    <vehicle id="0" depart="0.00">
        <route edges="A0B0 B0C0 C0D0 D0E0 E0F0 F0G0 G0H0 H0I0 I0J0 J0K0"/>
    </vehicle>
    <vehicle id="1" depart="4.00">
        <route edges="K0J0 J0I0 I0H0 H0G0 G0F0 F0E0 E0D0 D0C0 C0B0 B0A0"/>
    </vehicle>
    <vehicle id="2" depart="8.00">
        <route edges="F0E0 E0D0 D0C0 C0B0 B0A0"/>
    </vehicle>
    <vehicle id="5" depart="20.00">
        <route edges="K0J0 J0I0 I0H0 H0G0 G0F0 F0E0 E0D0 D0C0 C0B0 B0A0"/>
    </vehicle>
    <vehicle id="6" depart="24.00">
        <route edges="K0J0 J0I0 I0H0 H0G0 G0F0 F0E0 E0D0 D0C0 C0B0 B0A0"/>
    </vehicle>
    <vehicle id="7" depart="28.00">
        <route edges="A0B0 B0C0 C0D0 D0E0 E0F0 F0G0 G0H0 H0I0 I0J0 J0K0"/>
    </vehicle>
    <vehicle id="8" depart="32.00">
        <route edges="A0B0 B0C0 C0D0 D0E0 E0F0 F0G0 G0H0 H0I0 I0J0 J0K0"/>
    </vehicle>
    <vehicle id="9" depart="36.00">
        <route edges="K0J0 J0I0 I0H0 H0G0 G0F0 F0E0 E0D0 D0C0 C0B0 B0A0"/>
    </vehicle>
    <vehicle id="10" depart="40.00">
        <route edges="A0B0 B0C0 C0D0 D0E0 E0F0 F0G0 G0H0 H0I0 I0J0 J0K0"/>
    </vehicle>
    <vehicle id="11" depart="44.00">
        <route edges="K0J0 J0I0 I0H0 H0G0 G0F0 F0E0 E0D0 D0C0 C0B0 B0A0"/>
    </vehicle>
    <vehicle id="19" depart="76.00">
        <route edges="K0J0 J0I0 I0H0 H0G0 G0F0 F0E0 E0D0 D0C0 C0B0 B0A0"/>
    </vehicle>
    <vehicle id="23" depart="92.00">
        <route edges="K0J0 J0I0 I0H0 H0G0 G0F0 F0E0 E0D0 D0C0 C0B0 B0A0"/>
    </vehicle>
    <vehicle id="25" depart="100.00">
        <route edges="A0B0 B0C0 C0D0 D0E0 E0F0 F0G0 G0H0 H0I0 I0J0 J0K0"/>
    </vehicle>
    <vehicle id="29" depart="116.00">
        <route edges="K0J0 J0I0 I0H0 H0G0 G0F0 F0E0 E0D0 D0C0 C0B0 B0A0"/>
    </vehicle>
    <vehicle id="30" depart="120.00">
        <route edges="A0B0 B0C0 C0D0 D0E0 E0F0 F0G0 G0H0 H0I0 I0J0 J0K0"/>
    </vehicle>
    <vehicle id="35" depart="140.00">
        <route edges="E0D0 D0C0 C0B0 B0A0"/>
    </vehicle>
    <vehicle id="36" depart="144.00">
        <route edges="A0B0 B0C0 C0D0 D0E0 E0F0 F0G0 G0H0 H0I0 I0J0 J0K0"/>
    </vehicle>
    <vehicle id="39" depart="156.00">
        <route edges="F0G0 G0H0 H0I0 I0J0 J0K0"/>
    </vehicle>
    <vehicle id="41" depart="164.00">
        <route edges="K0J0 J0I0 I0H0 H0G0 G0F0 F0E0 E0D0 D0C0 C0B0 B0A0"/>
    </vehicle>
    <vehicle id="42" depart="168.00">
        <route edges="G0H0 H0I0 I0J0 J0K0"/>
    </vehicle>
    <vehicle id="43" depart="172.00">
        <route edges="K0J0 J0I0 I0H0 H0G0 G0F0 F0E0 E0D0 D0C0 C0B0 B0A0"/>
    </vehicle>
    <vehicle id="44" depart="176.00">
        <route edges="A0B0 B0C0 C0D0 D0E0 E0F0 F0G0 G0H0 H0I0 I0J0 J0K0"/>
    </vehicle>
    <vehicle id="45" depart="180.00">
        <route edges="K0J0 J0I0 I0H0 H0G0 G0F0 F0E0 E0D0 D0C0 C0B0 B0A0"/>
    </vehicle>
    <vehicle id="49" depart="196.00">
        <route edges="K0J0 J0I0 I0H0 H0G0 G0F0 F0E0 E0D0 D0C0 C0B0 B0A0"/>
    </vehicle>
</routes>
