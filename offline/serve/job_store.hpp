#pragma once
// The web server's jobs on disk: one folder per job under DATA/jobs/ID, holding the uploaded song, a
// job.json with the request and its state, and the results. Everything the server knows about a job is
// in job.json, so jobs survive a restart; each write of it is atomic.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "rt/beat/bar_pointer.hpp"

namespace d2m::serve {

enum class JobState { queued, running, done, failed };
const char* to_string(JobState s);

struct JobRecord {
  std::string id;           // 128 random bits, 32 lowercase hex digits
  JobState state = JobState::queued;
  double progress = 0;      // 0..1
  std::string stage;        // what it is doing: decoding, analysis, synthesis, writing
  std::string error;        // why it failed
  std::string song_name;    // the uploaded file's name, for display only (never a path)
  std::string song_file;    // the stored song's name inside the job folder ("song.wav")
  std::string motions;      // the library's name
  std::uint32_t seed = 1;
  int variations = 1;
  double min_bpm = BarPointerConfig{}.min_bpm, max_bpm = BarPointerConfig{}.max_bpm;  // the tempi the tracker considers
  double song_s = 0;
  double created = 0;       // Unix seconds
  double finished = 0;
  int interrupted = 0;      // times a stop or crash of the server caught it running
};

class JobStore {
 public:
  explicit JobStore(std::filesystem::path root);  // creates ROOT/jobs; throws InputError if it cannot

  static std::string new_id();                    // from the system's random source
  static bool valid_id(const std::string& id);    // exactly 32 lowercase hex digits

  std::filesystem::path dir(const std::string& id) const { return jobs_ / id; }
  void save(const JobRecord& job) const;
  // Every job with a readable job.json, oldest first. Folders without one (an upload that never
  // finished) are removed.
  std::vector<JobRecord> load_all() const;
  void remove(const std::string& id) const;

 private:
  std::filesystem::path jobs_;
};

}  // namespace d2m::serve
