<?xml version="1.0" encoding="UTF-8"?>
<!-- Bad input: the poly element is never closed, so SUMO cannot parse the file. -->
<additional>
  <poly id="corner" type="building.yes" color="255,230,230" fill="1" shape="105,105 141,105 141,141 105,141">
</additional>
