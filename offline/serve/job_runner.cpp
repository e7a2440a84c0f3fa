#include "job_runner.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "job_process.hpp"
#include "rt/core/error.hpp"

namespace d2m::serve {

namespace {
double now_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}
}  // namespace

JobRunner::JobRunner(const JobStore& store, const MotionCatalogue& motions, int workers, size_t max_queue,
                     std::string job_exe, double job_timeout_s)
    : store_(store), motions_(motions), max_queue_(max_queue), job_exe_(std::move(job_exe)), job_timeout_s_(job_timeout_s) {
  for (int i = 0; i < std::max(1, workers); ++i) threads_.emplace_back([this] { work(); });
}

JobRunner::~JobRunner() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stopping_ = true;
  }
  cv_.notify_all();
  for (auto& t : threads_) t.join();
}

int JobRunner::resume() {
  int n = 0;
  std::lock_guard<std::mutex> lock(mu_);
  for (JobRecord& j : store_.load_all()) {
    // A job running when the server went down twice is taken to be what brought it down: it fails
    // instead of taking the server down in a loop.
    if (j.state == JobState::running && ++j.interrupted >= 2) {
      j.state = JobState::failed;
      j.error = "the server stopped twice while this job ran (it may be what crashed it)";
      j.stage = "failed";
      store_.save(j);
    }
    if (j.state == JobState::queued || j.state == JobState::running) {
      j.state = JobState::queued;
      j.progress = 0;
      j.stage = "queued again after a restart";
      store_.save(j);
      queue_.push_back(j.id);
      ++n;
    }
    jobs_[j.id] = std::move(j);
  }
  cv_.notify_all();
  return n;
}

bool JobRunner::submit(JobRecord job) {
  std::unique_lock<std::mutex> lock(mu_);
  if (queue_.size() >= max_queue_) return false;
  job.state = JobState::queued;
  job.created = now_s();
  store_.save(job);
  queue_.push_back(job.id);
  jobs_[job.id] = std::move(job);
  lock.unlock();
  cv_.notify_one();
  return true;
}

std::optional<JobRecord> JobRunner::get(const std::string& id) const {
  std::lock_guard<std::mutex> lock(mu_);
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) return std::nullopt;
  return it->second;
}

int JobRunner::queue_position(const std::string& id) const {
  std::lock_guard<std::mutex> lock(mu_);
  const auto it = std::find(queue_.begin(), queue_.end(), id);
  return it == queue_.end() ? 0 : static_cast<int>(it - queue_.begin()) + 1;
}

size_t JobRunner::queued() const {
  std::lock_guard<std::mutex> lock(mu_);
  return queue_.size();
}

int JobRunner::running() const {
  std::lock_guard<std::mutex> lock(mu_);
  return running_;
}

void JobRunner::work() {
  std::unique_lock<std::mutex> lock(mu_);
  for (;;) {
    cv_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
    if (stopping_) return;
    const std::string id = queue_.front();
    queue_.pop_front();
    JobRecord& rec = jobs_[id];
    rec.state = JobState::running;
    rec.stage = "starting";
    const JobRecord snapshot = rec;
    ++running_;
    lock.unlock();
    std::string error;
    try {
      store_.save(snapshot);
      const CatalogueEntry* lib = motions_.find(snapshot.motions);
      if (!lib) throw InputError("the motion library " + snapshot.motions + " is no longer offered");
      const JobProcessResult r = run_job_process(
          job_exe_,
          {"serve-job", "--dir", store_.dir(id).string(), "--song", snapshot.song_file, "--db", lib->db_file, "--seed",
           std::to_string(snapshot.seed), "--variations", std::to_string(snapshot.variations), "--min-bpm",
           std::to_string(snapshot.min_bpm), "--max-bpm", std::to_string(snapshot.max_bpm)},
          job_timeout_s_, [&](double f, const std::string& stage) {
            std::lock_guard<std::mutex> g(mu_);
            jobs_[id].progress = std::clamp(f, 0.0, 1.0);
            jobs_[id].stage = stage;
          });
      if (!r.ok) error = r.error.empty() ? "failed" : r.error;
    } catch (const std::exception& e) {
      error = e.what();
    }
    // Reasons name files by their name in the job, not by the server's folders.
    const std::string dir = store_.dir(id).string() + "/";
    for (size_t p; (p = error.find(dir)) != std::string::npos;) error.erase(p, dir.size());
    lock.lock();
    --running_;
    JobRecord& done = jobs_[id];
    done.state = error.empty() ? JobState::done : JobState::failed;
    done.error = error;
    done.progress = error.empty() ? 1.0 : done.progress;
    done.stage = error.empty() ? "done" : "failed";
    done.finished = now_s();
    const JobRecord final_state = done;
    lock.unlock();
    try {
      store_.save(final_state);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "d2m serve: job %s: cannot record its state: %s\n", id.c_str(), e.what());
    }
    lock.lock();
  }
}

}  // namespace d2m::serve
