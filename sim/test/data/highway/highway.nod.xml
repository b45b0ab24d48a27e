<?xml version="1.0" encoding="UTF-8"?>
<!-- A straight 2 km motorway, two lanes each way, no junction in between: nowhere for an RSU. -->
<nodes>
  <node id="W" x="0" y="0" type="priority"/>
  <node id="E" x="2000" y="0" type="priority"/>
</nodes>
