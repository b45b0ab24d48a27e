<?xml version="1.0" encoding="UTF-8"?>
<!-- Straight and turning flows from every arm; a truck flow for equipped_types. -->
<routes>
  <vType id="car" vClass="passenger" length="4.6" width="1.9" height="1.5"/>
  <vType id="lorry" vClass="truck" length="10" width="2.5" height="3.5"/>
  <flow id="ns" type="car" from="NC" to="CS" begin="0" end="3600" vehsPerHour="600"/>
  <flow id="sn" type="car" from="SC" to="CN" begin="0" end="3600" vehsPerHour="600"/>
  <flow id="ew" type="car" from="EC" to="CW" begin="0" end="3600" vehsPerHour="600"/>
  <flow id="we" type="car" from="WC" to="CE" begin="0" end="3600" vehsPerHour="600"/>
  <flow id="nw" type="car" from="NC" to="CW" begin="0" end="3600" vehsPerHour="200"/>
  <flow id="se" type="lorry" from="SC" to="CE" begin="0" end="3600" vehsPerHour="200"/>
</routes>
