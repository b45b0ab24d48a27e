<?xml version="1.0" encoding="UTF-8"?>
<routes>
  <flow id="f" from="up" to="up" begin="0" end="100" vehsPerHour="720"/>
</routes>
