<?xml version="1.0" encoding="UTF-8"?>
<edges>
  <edge id="up" from="SW" to="NE" numLanes="1" speed="13.89"/>
  <edge id="down" from="NE" to="SW" numLanes="1" speed="13.89"/>
</edges>
