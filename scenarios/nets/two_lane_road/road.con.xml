<?xml version="1.0" encoding="UTF-8"?>
<!-- No turnarounds at the dead ends. -->
<connections>
</connections>
