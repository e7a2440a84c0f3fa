#pragma once
// A bounded pool of workers that run dance jobs one each, and a bounded queue in front of it: many
// uploads wait their turn instead of overloading the machine, and a full queue says so at once. Each job
// runs in its own process (`job_exe serve-job ...`), so a crash fails one job, not the server.
#include <condition_variable>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "job_store.hpp"
#include "motion_catalogue.hpp"

namespace d2m::serve {

class JobRunner {
 public:
  JobRunner(const JobStore& store, const MotionCatalogue& motions, int workers, size_t max_queue, std::string job_exe,
            double job_timeout_s);
  ~JobRunner();  // waits for the running jobs to finish; queued ones stay queued on disk
  JobRunner(const JobRunner&) = delete;
  JobRunner& operator=(const JobRunner&) = delete;

  // Jobs found on disk: done and failed ones are served, queued and running ones (interrupted by a
  // stop) are queued again, oldest first, whatever the queue limit. Returns how many were queued.
  int resume();
  // Records the job (job.json) and queues it; false if the queue is full (nothing recorded).
  bool submit(JobRecord job);
  std::optional<JobRecord> get(const std::string& id) const;
  int queue_position(const std::string& id) const;  // 1 = next; 0 = not waiting
  size_t queued() const;
  int running() const;
  int workers() const { return static_cast<int>(threads_.size()); }

 private:
  void work();

  const JobStore& store_;
  const MotionCatalogue& motions_;
  size_t max_queue_;
  std::string job_exe_;
  double job_timeout_s_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::map<std::string, JobRecord> jobs_;
  std::deque<std::string> queue_;
  int running_ = 0;
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace d2m::serve
