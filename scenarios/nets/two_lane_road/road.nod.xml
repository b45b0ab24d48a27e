<?xml version="1.0" encoding="UTF-8"?>
<!-- A straight rural road, one lane each way (NHTSA #20 overtaking). -->
<nodes>
  <node id="W" x="0.0" y="0.0" type="priority"/>
  <node id="E" x="600.0" y="0.0" type="priority"/>
</nodes>
