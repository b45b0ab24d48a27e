#include "tools/supervise.h"

#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <new>
#include <string_view>
#include <utility>

#include "sim/sumo_traffic.h"

namespace autocast::tools {

SharedProgress::SharedProgress() {
  void* m = mmap(nullptr, sizeof(sim::RunProgress), PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0);
  if (m == MAP_FAILED) throw std::bad_alloc();
  p_ = new (m) sim::RunProgress();
}
SharedProgress::~SharedProgress() {
  if (p_) munmap(p_, sizeof(sim::RunProgress));
}
SharedProgress::SharedProgress(SharedProgress&& o) noexcept : p_(std::exchange(o.p_, nullptr)) {}
SharedProgress& SharedProgress::operator=(SharedProgress&& o) noexcept {
  if (this != &o) {
    if (p_) munmap(p_, sizeof(sim::RunProgress));
    p_ = std::exchange(o.p_, nullptr);
  }
  return *this;
}
void SharedProgress::reset() const {
  p_->set(sim::RunPhase::kNotStarted);
  p_->sim_ns.store(0, std::memory_order_relaxed);
}

Expected<ChildEnd> run_in_child(const SharedProgress& progress, const std::function<int(sim::RunProgress&)>& body) {
  progress.reset();
  std::fflush(nullptr);
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) return Error{std::string("cannot start the run's process: fork: ") + std::strerror(errno)};
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGTERM);  // the run ends with the command that started it
    if (getppid() != parent) _exit(1); // ... even if that ended before the line above
    int code = 1;
    try {
      code = body(progress.get());
    } catch (const std::exception& e) {
      std::fprintf(stderr, "autocast: %s\n", e.what());
    }
    std::fflush(nullptr);
    _exit(code);  // no destructors of the parent's objects run twice
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return Error{std::string("cannot wait for the run's process: ") + std::strerror(errno)};
  if (WIFSIGNALED(status)) return ChildEnd{0, WTERMSIG(status)};
  return ChildEnd{WIFEXITED(status) ? WEXITSTATUS(status) : 1, 0};
}

namespace {

std::string signal_name(int signal) {
  if (const char* abbrev = sigabbrev_np(signal)) return std::string("SIG") + abbrev;
  return "signal " + std::to_string(signal);
}

// The first error SUMO's own schema validation finds in a configuration, folded to one line; "" when
// it finds none or cannot run. Only called after a crash, so it costs nothing on the normal path.
std::string sumo_validation_error(const std::filesystem::path& sumocfg) {
  const char* home = std::getenv("SUMO_HOME");
  const std::string cmd = std::string("SUMO_HOME='") + (home ? home : "/usr/share/sumo") + "' sumo -c '" + sumocfg.string() +
                          "' --xml-validation always --xml-validation.net always --xml-validation.routes always "
                          "--begin 0 --end 0 --no-step-log true --no-warnings true 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return "";
  std::string printed;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) printed.append(buf, n);
  pclose(p);
  return sim::fold_sumo_errors(printed);
}

}  // namespace

std::string crash_reason(int signal, const sim::RunProgress& progress, const scenarios::Scenario& sc) {
  const std::string sig = signal_name(signal);
  const std::string source = !sc.sumocfg.empty() ? sc.sumocfg.string() : sc.file.string();
  switch (progress.get()) {
    case sim::RunPhase::kNotStarted:
      return "the run crashed (" + sig + ") before it started: " + source;
    case sim::RunPhase::kLoadingSumo: {
      std::string why = "SUMO crashed (" + sig + ") while loading " + source;
      if (sc.sumocfg.empty()) return why + " (the network built from the scenario's plain XML)";
      const std::string invalid = sumo_validation_error(sc.sumocfg);
      if (!invalid.empty()) return why + ": its XML does not validate: " + invalid;
      return why + ": the network or its routes may be malformed though they validate against SUMO's schemas "
                   "(check with: sumo -c " + sc.sumocfg.string() + " --xml-validation always --xml-validation.net always)";
    }
    case sim::RunPhase::kSettingUp:
      return "the run crashed (" + sig + ") while setting up " + source + " (SUMO had loaded it; building the scene or the actors)";
    case sim::RunPhase::kRunning: {
      char at[32];
      std::snprintf(at, sizeof at, "%.2f", static_cast<double>(progress.sim_ns.load(std::memory_order_relaxed)) * 1e-9);
      return "the run crashed (" + sig + ") at t = " + at + " s of " + source;
    }
  }
  return "the run crashed (" + sig + "): " + source;
}

results::RunRecord failed_record(const scenarios::Scenario& sc, const std::string& error) {
  results::RunRecord rec = sim::run_record(sc);
  rec.status = results::RunStatus::kFailed;
  rec.error = error;
  return rec;
}

}  // namespace autocast::tools
