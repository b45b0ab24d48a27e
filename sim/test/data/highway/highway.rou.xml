<?xml version="1.0" encoding="UTF-8"?>
<routes>
  <vType id="car" vClass="passenger" length="4.5" width="1.8" maxSpeed="33.33"/>
  <flow id="east" type="car" begin="0" end="60" vehsPerHour="1800" departLane="best" departSpeed="max" from="WE" to="WE"/>
  <flow id="west" type="car" begin="0" end="60" vehsPerHour="1800" departLane="best" departSpeed="max" from="EW" to="EW"/>
</routes>
