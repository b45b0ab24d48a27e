<?xml version="1.0" encoding="UTF-8"?>
<edges>
  <edge id="WE" from="W" to="E" numLanes="2" speed="33.33"/>
  <edge id="EW" from="E" to="W" numLanes="2" speed="33.33"/>
</edges>
