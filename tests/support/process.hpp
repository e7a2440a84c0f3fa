#pragma once
// Background processes for the tests that start real services (jackd, Xvfb, d2m itself): spawn with a
// shell command line, output to a file, signal, wait with a timeout.
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>

extern char** environ;

namespace d2m::test {

class Process {
 public:
  Process() = default;
  // Runs `command` through /bin/sh, its stdout and stderr to `log_path`, in its own process group.
  Process(const std::string& command, const std::string& log_path) {
    const std::string full = "exec " + command + " >" + log_path + " 2>&1";
    const char* argv[] = {"/bin/sh", "-c", full.c_str(), nullptr};
    posix_spawnattr_t attr;
    posix_spawnattr_init(&attr);
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
    posix_spawnattr_setpgroup(&attr, 0);
    if (posix_spawn(&pid_, "/bin/sh", nullptr, &attr, const_cast<char* const*>(argv), environ) != 0) pid_ = -1;
    posix_spawnattr_destroy(&attr);
  }
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;
  ~Process() {
    if (pid_ > 0 && running()) {
      ::kill(-pid_, SIGKILL);
      ::waitpid(pid_, &status_, 0);
    }
  }
  bool started() const { return pid_ > 0; }
  pid_t pid() const { return pid_; }
  bool running() {
    if (pid_ <= 0 || done_) return false;
    const pid_t r = ::waitpid(pid_, &status_, WNOHANG);
    if (r == pid_) done_ = true;
    return !done_;
  }
  void signal(int sig) {
    if (pid_ > 0 && running()) ::kill(-pid_, sig);
  }
  // Exit code, or 128 + signal, or -1 on timeout.
  int wait(double timeout_s) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (running()) {
      if (std::chrono::steady_clock::now() > end) return -1;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (pid_ <= 0) return -1;
    return WIFEXITED(status_) ? WEXITSTATUS(status_) : 128 + WTERMSIG(status_);
  }

 private:
  pid_t pid_ = -1;
  int status_ = 0;
  bool done_ = false;
};

}  // namespace d2m::test
