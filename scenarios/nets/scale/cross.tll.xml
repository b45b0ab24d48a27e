<?xml version="1.0" encoding="UTF-8"?>
<!-- Link order (netconvert, clockwise from north): N_in 0-3, E_in 4-7, S_in 8-11, W_in 12-15;
     per approach: right, straight (lane 0), straight (lane 1), left. North-south is green first. -->
<tlLogics>
  <tlLogic id="C" type="static" programID="0" offset="0">
    <phase duration="40" state="GGGgrrrrGGGgrrrr"/>
    <phase duration="3"  state="yyyyrrrryyyyrrrr"/>
    <phase duration="2"  state="rrrrrrrrrrrrrrrr"/>
    <phase duration="30" state="rrrrGGGgrrrrGGGg"/>
    <phase duration="3"  state="rrrryyyyrrrryyyy"/>
    <phase duration="2"  state="rrrrrrrrrrrrrrrr"/>
  </tlLogic>
</tlLogics>
