<?xml version="1.0" encoding="UTF-8"?>
<!-- The south-west corner of buildings.poly.xml as grass: nothing between the two cars occludes. -->
<additional>
  <poly id="corner" type="landuse.grass" color="200,255,200" fill="1" layer="-1.00" shape="105,105 141,105 141,141 105,141 105,105"/>
</additional>
