#pragma once
// External programs (ffmpeg) started from an argument vector with posix_spawn, never through a
// shell: no text a user gives (an output folder, a file name) is ever parsed as a command.

#include <engine/core/result.hpp>

#include <sys/types.h>

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace engine::core {

/// The executable `name` on $PATH (as execvp would find it), or an empty path.
std::filesystem::path find_program(std::string_view name);

/// A running child. Its standard input is a pipe fed by write() (or /dev/null), its output and
/// errors go where this process's go. The destructor closes the pipe and waits.
class ChildProcess {
 public:
  /// Starts `program` with `args` (args[0] is the program's own name as it sees it). Given an
  /// `out` or `err` file, the child's standard output or errors go there (created or truncated).
  /// The same path for both: one file holding both, in the order they were written.
  static Result<ChildProcess> spawn(const std::filesystem::path& program, const std::vector<std::string>& args,
                                    bool pipe_stdin, const std::filesystem::path& out = {},
                                    const std::filesystem::path& err = {});

  ChildProcess(ChildProcess&& other) noexcept;
  ChildProcess& operator=(ChildProcess&& other) noexcept;
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  ~ChildProcess();

  /// Writes all bytes to the child's input. An error (not a SIGPIPE) when the child has gone.
  Status write(const void* data, std::size_t size);
  /// Closes the input, waits for the child; its exit code, or an error when a signal killed it.
  Result<int> finish();
  /// As finish(), but a child still running after `seconds` is killed (SIGKILL) and reaped, and
  /// the result is an error saying so. Waiting on a child that may hang (a driver fed bad input).
  Result<int> finish_within(double seconds);

  pid_t pid() const { return pid_; }

 private:
  ChildProcess(pid_t pid, int input) : pid_(pid), input_(input) {}
  void finish_quietly();
  Result<int> exit_code(int wait_status) const;
  pid_t pid_ = -1;
  int input_ = -1;
  std::string name_;
};

/// Runs a program to its end with no input; its exit code. `args` as for spawn (args[0] is the
/// program's own name: the options start at args[1]); `out` and `err` as for spawn.
Result<int> run_program(const std::filesystem::path& program, const std::vector<std::string>& args,
                        const std::filesystem::path& out = {}, const std::filesystem::path& err = {});

}  // namespace engine::core
