<?xml version="1.0" encoding="UTF-8"?>
<!-- Two nodes in longitude (x) / latitude (y) near Munich, projected to UTM zone 32 north by
     netconvert's proj.utm option into geo.net.xml (results/test/geo_export_test.cc). The south-west
     node and the north-east one are the corners of both boundaries, so convBoundary's corners are
     exactly origBoundary's (with more nodes, meridian convergence moves the projected box's corners
     off the nodes by metres). -->
<nodes>
  <node id="SW" x="11.5700" y="48.1400"/>
  <node id="NE" x="11.5760" y="48.1440"/>
</nodes>
