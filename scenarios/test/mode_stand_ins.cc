// The cooperation modes are sim's registry (sim/modes.cc), handed to the schema before main
// (register_mode_choice). These tests do not link sim, so they register the same names as stand-ins,
// the same way.
#include "scenarios/params.h"

namespace {
const bool registered = [] {
  autocast::scenarios::register_mode_choice("single", "own sensors");
  autocast::scenarios::register_mode_choice("autocast", "shared objects");
  autocast::scenarios::register_mode_choice("oracle", "every relevant object delivered instantly");
  autocast::scenarios::register_mode_choice("cpm", "ETSI collective perception messages (TS 103 324) on cpm.mac");
  return true;
}();
}  // namespace
