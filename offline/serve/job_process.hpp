#pragma once
// Each web job runs in a child process (`d2m serve-job`), so a job that crashes, runs out of memory or
// hangs takes down only itself: the server records it as failed and goes on serving.
#include <functional>
#include <string>
#include <vector>

namespace d2m::serve {

struct JobProcessResult {
  bool ok = false;
  std::string error;  // why it failed, in words: the job's own message, or how its process ended
};

// Runs `exe args...` and waits for it. The child's lines "progress FRACTION STAGE" go to `progress`; any
// other line it prints is kept as the error text. The child is killed after `timeout_s`, and if the
// server dies first. Never throws for what the child does.
JobProcessResult run_job_process(const std::string& exe, const std::vector<std::string>& args, double timeout_s,
                                 const std::function<void(double, const std::string&)>& progress);

// What a job process prints for each step (the other side of the above).
void report_job_progress(double fraction, const char* stage);

}  // namespace d2m::serve
