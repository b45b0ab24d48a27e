// Private to sim/sumo_*.cc (never included by a public header: it includes libsumo): a libsumo call
// whose exception becomes an Error naming what was being done.
#pragma once

#include <exception>
#include <string>
#include <string_view>

#include <libsumo/libsumo.h>

#include "sim/core/status.h"

namespace autocast::sim {

// libsumo's exception texts may span lines ("The edge 'x' ... is not known.\n The route can not be
// build."): one line, each line break and the indent after it one space.
inline std::string one_line(std::string_view text) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '\n' && text[i] != '\r') {
      out += text[i];
      continue;
    }
    while (i + 1 < text.size() && (text[i + 1] == ' ' || text[i + 1] == '\n' || text[i + 1] == '\r' || text[i + 1] == '\t')) ++i;
    if (i + 1 < text.size() && !out.empty()) out += ' ';
  }
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

template <class F>
Status guarded(const std::string& what, F&& f) {
  try {
    f();
  } catch (const libsumo::TraCIException& e) {
    return Error{"SUMO: " + what + ": " + one_line(e.what())};
  } catch (const std::exception& e) {
    return Error{"SUMO: " + what + ": " + one_line(e.what())};
  }
  return ok_status();
}

}  // namespace autocast::sim
