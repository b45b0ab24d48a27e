// A crash inside a library ends one run, never the user's command. libsumo (and Embree, OpenCV) run
// in our process; a malformed network can make SUMO dereference null while loading, which no C++
// error handling catches. So every simulation the CLI starts runs in a forked child: `run` forks one,
// and each sweep worker is one. The child writes how far it got (sim::RunProgress) into memory shared
// with the parent, which turns a fatal signal into one line naming the phase and the inputs.
#pragma once

#include <functional>
#include <string>

#include "scenarios/scenario.h"
#include "sim/run.h"

namespace autocast::tools {

// A sim::RunProgress in anonymous shared memory: written by a forked child, read by the parent after
// the child ended. Not copyable (the mapping has one owner).
class SharedProgress {
 public:
  SharedProgress();
  ~SharedProgress();
  SharedProgress(const SharedProgress&) = delete;
  SharedProgress& operator=(const SharedProgress&) = delete;
  SharedProgress(SharedProgress&& o) noexcept;
  SharedProgress& operator=(SharedProgress&& o) noexcept;
  sim::RunProgress& get() const { return *p_; }
  void reset() const;

 private:
  sim::RunProgress* p_ = nullptr;
};

// How a child ended: by exit (its code) or by a signal.
struct ChildEnd {
  int exit_code = 0;  // when signal == 0
  int signal = 0;     // the fatal signal, 0 when it exited
};

// Forks; the child runs body(progress.get()) and _exits with its return value (a C++ exception
// escaping body is a failed run: exit 1). The parent waits and returns how the child ended; `progress`
// then holds how far it got. Error when fork fails.
Expected<ChildEnd> run_in_child(const SharedProgress& progress, const std::function<int(sim::RunProgress&)>& body);

// "SUMO crashed (SIGSEGV) while loading F: ..." / "the run crashed (SIGABRT) at t = 12.4 s of F":
// one line for a run that died from `signal` after reaching `progress`. A crash while SUMO loaded a
// user's configuration is checked with SUMO's own XML validation (the `sumo` binary against the
// schemas in $SUMO_HOME/data/xsd), whose first error is quoted.
std::string crash_reason(int signal, const sim::RunProgress& progress, const scenarios::Scenario& sc);

// The run's `runs` row for a failure with `error` (status failed, the inputs' digests included).
results::RunRecord failed_record(const scenarios::Scenario& sc, const std::string& error);

}  // namespace autocast::tools
