<?xml version="1.0" encoding="UTF-8"?>
<edges>
  <edge id="eastbound" from="W" to="E" numLanes="1" speed="13.89" width="3.5"/>
  <edge id="westbound" from="E" to="W" numLanes="1" speed="13.89" width="3.5"/>
</edges>
