#include "tools/cli_util.h"

#include <signal.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <mutex>
#include <string>

#include <CLI/CLI.hpp>

namespace autocast::tools {

namespace fs = std::filesystem;

void fail(std::string_view command, std::string_view message, int code) {
  const std::string prefix = command.empty() ? std::string("autocast") : "autocast " + std::string(command);
  std::fprintf(stderr, "%s: %.*s\n", prefix.c_str(), static_cast<int>(message.size()), message.data());
  std::fflush(stderr);
  throw CLI::RuntimeError(code);
}

void fail(std::string_view command, const Error& e, int code) { fail(command, e.message, code); }

void fail(const Error& e, int code) { fail(std::string_view(), e.message, code); }

bool is_sqlite_file(const fs::path& path) {
  std::ifstream f(path, std::ios::binary);
  char head[16] = {};
  return f.read(head, sizeof head) && std::memcmp(head, "SQLite format 3", 16) == 0;
}

Status check_output_path(const std::string& option, const std::string& path, const std::vector<std::string>& inputs,
                         Overwrite overwrite, const std::string& force_hint) {
  const std::string what = option + " '" + path + "'";
  if (path.empty()) return Error{option + ": expected a file path"};
  std::error_code ec;
  const fs::path p(path);
  const fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
  if (!fs::exists(dir, ec)) return Error{what + ": folder '" + dir.string() + "' does not exist"};
  if (!fs::is_directory(dir, ec)) return Error{what + ": '" + dir.string() + "' is not a folder"};
  if (fs::is_directory(p, ec)) return Error{what + " is a folder; expected a file path"};
  const bool exists = fs::exists(p, ec);
  for (const auto& in : inputs) {
    std::error_code e2;
    if (exists && fs::exists(in, e2) && fs::equivalent(p, in, e2))
      return Error{what + " is the input '" + in + "'; refusing to write over an input"};
  }
  if (exists && overwrite != Overwrite::kUpdate && is_sqlite_file(p))
    return Error{what + " is an existing SQLite database; refusing to write over it (choose another path)"};
  if (exists && overwrite == Overwrite::kNever)
    return Error{what + " already exists" + (force_hint.empty() ? std::string() : "; " + force_hint)};
  if (access(dir.c_str(), W_OK | X_OK) != 0)
    return Error{what + ": folder '" + dir.string() + "' is not writable (" + std::strerror(errno) + ")"};
  return ok_status();
}

namespace {

// The temporaries the signal handler removes: plain char arrays, since a handler may only call
// async-signal-safe functions (unlink) and must not allocate.
constexpr int kSlots = 32;
struct Slot {
  std::atomic<bool> active{false};
  std::array<char, 4096> path{};
};
std::array<Slot, kSlots> g_slots;
std::mutex g_slots_mutex;  // registration only (never taken in the handler)
struct sigaction g_old_int {}, g_old_term {};

void remove_temporaries(int sig) {
  for (auto& s : g_slots)
    if (s.active.load()) unlink(s.path.data());
  // The earlier disposition (the default: end the process) handles the signal once this returns.
  sigaction(sig, sig == SIGINT ? &g_old_int : &g_old_term, nullptr);
  raise(sig);
}

void install_handler_once() {
  static std::once_flag once;
  std::call_once(once, [] {
    for (int sig : {SIGINT, SIGTERM}) {
      struct sigaction old {};
      sigaction(sig, nullptr, &old);
      (sig == SIGINT ? g_old_int : g_old_term) = old;
      if (old.sa_handler == SIG_IGN) continue;  // a background job: the signal is not ours to catch
      struct sigaction sa {};
      sa.sa_handler = remove_temporaries;
      sigemptyset(&sa.sa_mask);
      sigaction(sig, &sa, nullptr);
    }
  });
}

int register_slot(const std::string& path) {
  install_handler_once();
  std::lock_guard<std::mutex> lock(g_slots_mutex);
  if (path.size() >= g_slots[0].path.size()) return -1;
  for (int k = 0; k < kSlots; ++k) {
    Slot& s = g_slots[static_cast<std::size_t>(k)];
    if (s.active.load()) continue;
    std::memcpy(s.path.data(), path.c_str(), path.size() + 1);
    s.active.store(true);
    return k;
  }
  return -1;  // more temporaries than slots: still removed by the destructor, not on a signal
}

void release_slot(int k) {
  if (k < 0) return;
  std::lock_guard<std::mutex> lock(g_slots_mutex);
  g_slots[static_cast<std::size_t>(k)].active.store(false);
}

}  // namespace

PendingFile::PendingFile(const fs::path& final_path, std::vector<std::string> side_suffixes)
    : final_(final_path.string()), side_suffixes_(std::move(side_suffixes)) {
  const fs::path dir = final_path.parent_path();
  const std::string name = "." + final_path.stem().string() + ".partial-" + std::to_string(getpid()) +
                           final_path.extension().string();
  tmp_ = (dir / name).string();
  slots_.push_back(register_slot(tmp_));
  for (const auto& suffix : side_suffixes_) slots_.push_back(register_slot(tmp_ + suffix));
}

PendingFile::~PendingFile() {
  std::error_code ec;
  if (!committed_) fs::remove(tmp_, ec);
  for (const auto& suffix : side_suffixes_) fs::remove(tmp_ + suffix, ec);
  for (int k : slots_) release_slot(k);
}

Status PendingFile::commit() {
  std::error_code ec;
  fs::rename(tmp_, final_, ec);
  if (ec) return Error{"cannot move the finished file '" + tmp_ + "' to '" + final_ + "': " + ec.message()};
  committed_ = true;
  release_slot(slots_.front());
  return ok_status();
}

}  // namespace autocast::tools
