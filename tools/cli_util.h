// Helpers shared by the CLI commands: turn an error into one line on stderr and an exit code; check an
// output path before the work; write it under a temporary name that a crash, an error or Ctrl-C removes.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "sim/core/status.h"

namespace autocast::tools {

// Prints "autocast <command>: <message>" ("autocast: <message>" when command is empty) to stderr and
// ends the command with exit code `code` (main turns the exception into the process exit code).
// Exit codes: 2 = bad input (the default), 1 = a run or a check failed.
[[noreturn]] void fail(std::string_view command, std::string_view message, int code = 2);
[[noreturn]] void fail(std::string_view command, const Error& e, int code = 2);
[[noreturn]] void fail(const Error& e, int code = 2);  // "autocast: <message>"

// The value of `e`, or fail(e.error(), code).
template <class T>
T take(Expected<T> e, int code = 2) {
  if (!e.ok()) fail(e.error(), code);
  return std::move(e).value();
}

// True when `path` is a file that starts with SQLite's header ("SQLite format 3"), whatever its name.
bool is_sqlite_file(const std::filesystem::path& path);

// What a command may write over at its output path.
enum class Overwrite {
  kNever,          // an existing file is refused (export without --force, merge)
  kPlainFiles,     // an existing file is replaced unless it is an SQLite database (render, export --force)
  kUpdate,         // an existing file there is replaced by an update of it (merge --update); none is fine
};

// The checks every writing command makes before its work: `option` ("--geojson") names the path in the
// message. Error (one line, the reason) when its folder does not exist or is not writable, when it is
// a folder, when it is (or links to) one of `inputs`, when it is an SQLite database, or when it exists
// and `overwrite` is kNever (then `force_hint`, e.g. "pass --force to replace it", is added).
Status check_output_path(const std::string& option, const std::string& path, const std::vector<std::string>& inputs,
                         Overwrite overwrite, const std::string& force_hint = "");

// A file written under a temporary name beside its final path (".NAME.partial-PID.EXT": same folder, so
// the rename is atomic; same extension, so OpenCV picks the format) and renamed into place by commit().
// Until then the temporary (and `side_suffixes` of it, e.g. SQLite's "-wal", "-shm") is removed when
// this object dies, and when the process gets SIGINT or SIGTERM (the signal then ends it as usual).
class PendingFile {
 public:
  explicit PendingFile(const std::filesystem::path& final_path, std::vector<std::string> side_suffixes = {});
  ~PendingFile();
  PendingFile(const PendingFile&) = delete;
  PendingFile& operator=(const PendingFile&) = delete;

  const std::string& path() const { return tmp_; }
  // Renames the temporary onto the final path; Error (with the reason) when that fails.
  Status commit();

 private:
  std::string final_, tmp_;
  std::vector<std::string> side_suffixes_;
  std::vector<int> slots_;  // in the signal handler's table
  bool committed_ = false;
};

}  // namespace autocast::tools
