<?xml version="1.0" encoding="UTF-8"?>
<!-- Two cars standing 100 m up the south and the west arm of ../junction (centre at 150,150), so the
     building at the south-west corner stands between them (sim/test/buildings_test.cc). -->
<routes>
  <vType id="car" vClass="passenger" length="4.6" width="1.9" height="1.5"/>
  <vehicle id="south" type="car" depart="0" departPos="100" departSpeed="0">
    <route edges="SC CN"/>
  </vehicle>
  <vehicle id="west" type="car" depart="0" departPos="100" departSpeed="0">
    <route edges="WC CE"/>
  </vehicle>
</routes>
