// Private to sim/sumo_*.cc (never included by a public header: it includes libsumo): a libsumo call
// whose exception becomes an Error naming what was being done.
#pragma once

#include <exception>
#include <string>

#include <libsumo/libsumo.h>

#include "sim/core/status.h"

namespace autocast::sim {

template <class F>
Status guarded(const std::string& what, F&& f) {
  try {
    f();
  } catch (const libsumo::TraCIException& e) {
    return Error{"SUMO: " + what + ": " + e.what()};
  } catch (const std::exception& e) {
    return Error{"SUMO: " + what + ": " + e.what()};
  }
  return ok_status();
}

}  // namespace autocast::sim
