#include <engine/core/process.hpp>

#include <engine/core/fs.hpp>
#include <engine/core/log.hpp>

#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <ctime>

extern char** environ;

namespace engine::core {

std::filesystem::path find_program(std::string_view name) {
  if (name.empty()) return {};
  auto executable = [](const std::filesystem::path& p) {
    std::error_code ec;
    return std::filesystem::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0;
  };
  if (name.find('/') != std::string_view::npos) return executable(name) ? std::filesystem::path(name) : std::filesystem::path();
  const char* env = std::getenv("PATH");
  std::string_view path = env ? env : "/usr/local/bin:/usr/bin:/bin";
  while (true) {
    auto colon = path.find(':');
    std::string_view dir = path.substr(0, colon);
    auto candidate = std::filesystem::path(dir.empty() ? "." : std::string(dir)) / std::string(name);
    if (executable(candidate)) return candidate;
    if (colon == std::string_view::npos) return {};
    path.remove_prefix(colon + 1);
  }
}

Result<ChildProcess> ChildProcess::spawn(const std::filesystem::path& program, const std::vector<std::string>& args,
                                         bool pipe_stdin, const std::filesystem::path& out,
                                         const std::filesystem::path& err) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  int fds[2] = {-1, -1};
  if (pipe_stdin && ::pipe2(fds, O_CLOEXEC) != 0)
    return fail(ErrorCode::io_error, "{}: cannot make a pipe: {}", program.string(), std::strerror(errno));
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (pipe_stdin)
    posix_spawn_file_actions_adddup2(&actions, fds[0], 0);  // dup2 clears O_CLOEXEC on the child's copy
  else
    posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  if (!out.empty()) posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  // one file for both: stderr shares stdout's descriptor (two opens with O_TRUNC would write over each other)
  if (!err.empty() && !out.empty() && err == out)
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
  else if (!err.empty())
    posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  // the child starts with default signal dispositions (this process may ignore SIGPIPE)
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t defaults;
  sigemptyset(&defaults);
  sigaddset(&defaults, SIGPIPE);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGDEF);
  pid_t pid = -1;
  int rc = ::posix_spawn(&pid, program.c_str(), &actions, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  if (pipe_stdin) ::close(fds[0]);
  if (rc != 0) {
    if (pipe_stdin) ::close(fds[1]);
    return fail(ErrorCode::io_error, "{}: cannot start: {}", program.string(), std::strerror(rc));
  }
  ChildProcess child(pid, pipe_stdin ? fds[1] : -1);
  child.name_ = program.filename().string();
  return child;
}

ChildProcess::ChildProcess(ChildProcess&& other) noexcept
    : pid_(std::exchange(other.pid_, -1)), input_(std::exchange(other.input_, -1)), name_(std::move(other.name_)) {}

ChildProcess& ChildProcess::operator=(ChildProcess&& other) noexcept {
  if (this != &other) {
    finish_quietly();
    pid_ = std::exchange(other.pid_, -1);
    input_ = std::exchange(other.input_, -1);
    name_ = std::move(other.name_);
  }
  return *this;
}

ChildProcess::~ChildProcess() { finish_quietly(); }

void ChildProcess::finish_quietly() {
  if (pid_ < 0) return;
  // a child dropped without finish(): reaped here so it is no zombie; how it ended is only logged
  if (auto code = finish(); !code) log_debug("{}", code.error().message);
  else if (*code != 0) log_debug("{}: exit status {}", name_, *code);
}

Status ChildProcess::write(const void* data, std::size_t size) {
  if (input_ < 0) return fail(ErrorCode::io_error, "{}: its input is closed", name_);
  // a child that died makes the write raise SIGPIPE, which would kill this process: block it for
  // the write on this thread and take back a pending one, so the failure is an error instead
  sigset_t pipe_set, old;
  sigemptyset(&pipe_set);
  sigaddset(&pipe_set, SIGPIPE);
  pthread_sigmask(SIG_BLOCK, &pipe_set, &old);
  const int err = write_all(input_, std::string_view(static_cast<const char*>(data), size)).value();
  if (err == EPIPE) {
    struct timespec zero {0, 0};
    sigtimedwait(&pipe_set, nullptr, &zero);
  }
  pthread_sigmask(SIG_SETMASK, &old, nullptr);
  if (err != 0) return fail(ErrorCode::io_error, "{}: writing to it failed: {}", name_, std::strerror(err));
  return {};
}

Result<int> ChildProcess::finish() {
  if (input_ >= 0) ::close(input_), input_ = -1;
  if (pid_ < 0) return fail(ErrorCode::internal, "{}: already finished", name_);
  int status = 0;
  pid_t r;
  do r = ::waitpid(pid_, &status, 0);
  while (r < 0 && errno == EINTR);
  pid_ = -1;
  if (r < 0) return fail(ErrorCode::io_error, "{}: cannot wait for it: {}", name_, std::strerror(errno));
  return exit_code(status);
}

Result<int> ChildProcess::exit_code(int status) const {
  if (WIFSIGNALED(status)) {
    const char* abbrev = sigabbrev_np(WTERMSIG(status));
    return fail(ErrorCode::io_error, "{}: killed by signal {} (SIG{})", name_, WTERMSIG(status), abbrev ? abbrev : "?");
  }
  return WEXITSTATUS(status);
}

Result<int> ChildProcess::finish_within(double seconds) {
  if (input_ >= 0) ::close(input_), input_ = -1;
  if (pid_ < 0) return fail(ErrorCode::internal, "{}: already finished", name_);
  // polled: a 5 ms nap between looks costs nothing beside what such a child does
  struct timespec start {};
  ::clock_gettime(CLOCK_MONOTONIC, &start);
  while (true) {
    int status = 0;
    pid_t r = ::waitpid(pid_, &status, WNOHANG);
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) {
      pid_ = -1;
      return fail(ErrorCode::io_error, "{}: cannot wait for it: {}", name_, std::strerror(errno));
    }
    if (r == pid_) {
      pid_ = -1;
      return exit_code(status);
    }
    struct timespec now {};
    ::clock_gettime(CLOCK_MONOTONIC, &now);
    if (double(now.tv_sec - start.tv_sec) + 1e-9 * double(now.tv_nsec - start.tv_nsec) > seconds) {
      ::kill(pid_, SIGKILL);
      (void)finish();
      return fail(ErrorCode::io_error, "{}: did not finish within {:.0f} s and was stopped", name_, seconds);
    }
    struct timespec nap {0, 5'000'000};
    ::nanosleep(&nap, nullptr);
  }
}

Result<int> run_program(const std::filesystem::path& program, const std::vector<std::string>& args,
                        const std::filesystem::path& out, const std::filesystem::path& err) {
  auto child = ChildProcess::spawn(program, args, false, out, err);
  if (!child) return unexpected(child.error());
  return child->finish();
}

}  // namespace engine::core
