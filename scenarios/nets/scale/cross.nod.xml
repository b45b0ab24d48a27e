<?xml version="1.0" encoding="UTF-8"?>
<!-- The scale scenario's junction: the cross of nets/intersection with 500 m arms (room for 200 vehicles). -->
<nodes>
  <node id="C" x="0.0" y="0.0" type="traffic_light" tl="C"/>
  <node id="N" x="0.0" y="500.0" type="priority"/>
  <node id="S" x="0.0" y="-500.0" type="priority"/>
  <node id="E" x="500.0" y="0.0" type="priority"/>
  <node id="W" x="-500.0" y="0.0" type="priority"/>
</nodes>
