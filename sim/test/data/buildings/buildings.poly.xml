<?xml version="1.0" encoding="UTF-8"?>
<!-- Polygons around ../junction as polyconvert writes them from OpenStreetMap (types "key.value",
     OSM tags as params), plus the cases the building rule must get right (sim/test/buildings_test.cc). -->
<additional>
  <!-- South-west corner, between the two cars of two_cars.rou.xml: height as OSM writes it. -->
  <poly id="corner" type="building.yes" color="255,230,230" fill="1" layer="-1.00" shape="105,105 141,105 141,141 105,141 105,105">
    <param key="height" value="25 m"/>
  </poly>
  <!-- North-east corner: 4 levels, no height (4 x 3 m). -->
  <poly id="levels" type="building.house" color="255,230,230" fill="1" layer="-1.00" shape="159,159 195,159 195,195 159,195 159,159">
    <param key="building:levels" value="4"/>
  </poly>
  <!-- South-east corner: neither param (the default height). -->
  <poly id="plain" type="building" color="255,230,230" fill="1" layer="-1.00" shape="159,105 195,105 195,141 159,141"/>
  <!-- North-west corner: grass, not an occluder. -->
  <poly id="grass" type="landuse.grass" color="200,255,200" fill="1" layer="-1.00" shape="105,159 141,159 141,195 105,195 105,159"/>
  <poly id="parking" type="amenity.parking" color="184,184,184" fill="1" layer="-1.00" shape="20,20 60,20 60,60 20,60 20,20"/>
  <!-- A building drawn as an unfilled but closed outline: still a building. -->
  <poly id="outline" type="building" color="255,230,230" fill="0" layer="-1.00" shape="20,250 40,250 40,270 20,270 20,250"/>
  <!-- An open line of type building (fill 0, not closed): not a building. -->
  <poly id="line" type="building" color="255,230,230" fill="0" layer="-1.00" shape="250,20 290,20 290,40"/>
  <!-- Fewer than 3 distinct points: skipped. -->
  <poly id="sliver" type="building.yes" color="255,230,230" fill="1" layer="-1.00" shape="200,20 210,20 210,20 200,20"/>
</additional>
