#include "job_process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace d2m::serve {

namespace {

constexpr size_t kMaxErrorText = 4096;  // the tail of what the child printed, enough for any message

// The text a failed child printed, as a one-line reason: "d2m: " and "d2m serve-job: " prefixes gone.
std::string reason_from(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  for (const char* prefix : {"d2m serve-job: ", "d2m: "}) {
    for (size_t p; (p = text.find(prefix)) != std::string::npos;) text.erase(p, std::strlen(prefix));
  }
  for (char& c : text)
    if (c == '\n') c = ' ';
  return text;
}

void handle_line(const std::string& line, std::string& other,
                 const std::function<void(double, const std::string&)>& progress) {
  double f = 0;
  int used = 0;
  if (line.rfind("progress ", 0) == 0 && std::sscanf(line.c_str() + 9, "%lf %n", &f, &used) == 1 && used > 0) {
    progress(f, line.substr(9 + static_cast<size_t>(used)));
    return;
  }
  other += line;
  other += '\n';
  if (other.size() > kMaxErrorText) other.erase(0, other.size() - kMaxErrorText);
}

}  // namespace

void report_job_progress(double fraction, const char* stage) {
  std::printf("progress %.4f %s\n", fraction, stage);
  std::fflush(stdout);
}

JobProcessResult run_job_process(const std::string& exe, const std::vector<std::string>& args, double timeout_s,
                                 const std::function<void(double, const std::string&)>& progress) {
  // Everything the child needs is built before fork: after it, only async-signal-safe calls.
  std::vector<std::string> all{exe};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) return {false, std::string("cannot start the job: pipe: ") + std::strerror(errno)};
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) {
    close(fds[0]);
    close(fds[1]);
    return {false, std::string("cannot start the job: fork: ") + std::strerror(errno)};
  }
  if (pid == 0) {
    // Dies with the server's worker thread, so no job outlives a killed server. Its own process group
    // keeps a Ctrl-C meant for the server from failing the job: the server stops, and the job, killed
    // with it, runs again at the next start. Signals the server blocks for its watcher are unblocked.
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(1);
    setpgid(0, 0);
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    dup2(fds[1], STDOUT_FILENO);
    dup2(fds[1], STDERR_FILENO);
    close_range(3, ~0U, 0);  // the server's sockets stay with the server
    execv(exe.c_str(), argv.data());
    const char msg[] = "cannot run the d2m binary for the job\n";
    if (write(STDERR_FILENO, msg, sizeof msg - 1) < 0) _exit(127);
    _exit(127);
  }
  close(fds[1]);

  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  std::string pending, other;
  bool timed_out = false;
  char buf[4096];
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()).count();
    if (left <= 0) {
      timed_out = true;
      break;
    }
    pollfd p{fds[0], POLLIN, 0};
    const int r = poll(&p, 1, static_cast<int>(std::min<long long>(left, 1000)));
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) continue;
    const ssize_t n = read(fds[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;  // the child closed its end: it has ended
    pending.append(buf, static_cast<size_t>(n));
    for (size_t nl; (nl = pending.find('\n')) != std::string::npos;) {
      handle_line(pending.substr(0, nl), other, progress);
      pending.erase(0, nl + 1);
    }
  }
  close(fds[0]);
  if (timed_out) kill(pid, SIGKILL);
  if (!pending.empty()) handle_line(pending, other, progress);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (timed_out) {
    char b[120];
    std::snprintf(b, sizeof b, "the job took longer than %g s and was stopped", timeout_s);
    return {false, b};
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return {true, {}};
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    const char* what = sigdescr_np(sig);
    return {false, "the job's process crashed (signal " + std::to_string(sig) + ", " + (what ? what : "unknown") +
                       ")"};
  }
  std::string reason = reason_from(other);
  if (reason.empty()) reason = "the job failed (exit " + std::to_string(WEXITSTATUS(status)) + ")";
  return {false, reason};
}

}  // namespace d2m::serve
