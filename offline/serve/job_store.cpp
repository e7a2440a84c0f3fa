#include "job_store.hpp"

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "rt/core/atomic_file.hpp"
#include "rt/core/error.hpp"

namespace d2m::serve {
namespace fs = std::filesystem;
using nlohmann::json;

const char* to_string(JobState s) {
  switch (s) {
    case JobState::queued: return "queued";
    case JobState::running: return "running";
    case JobState::done: return "done";
    case JobState::failed: return "failed";
  }
  return "failed";
}

namespace {

JobState state_from(const std::string& s) {
  for (JobState st : {JobState::queued, JobState::running, JobState::done, JobState::failed})
    if (s == to_string(st)) return st;
  throw InputError("unknown job state " + s);
}

json to_json(const JobRecord& j) {
  return {{"id", j.id},           {"state", to_string(j.state)}, {"progress", j.progress}, {"stage", j.stage},
          {"error", j.error},     {"song_name", j.song_name},    {"song_file", j.song_file}, {"motions", j.motions},
          {"seed", j.seed},       {"variations", j.variations},  {"min_bpm", j.min_bpm},     {"max_bpm", j.max_bpm},
          {"song_s", j.song_s},   {"created", j.created},
          {"finished", j.finished}, {"interrupted", j.interrupted}};
}

JobRecord from_json(const json& v) {
  JobRecord j;
  j.id = v.at("id").get<std::string>();
  j.state = state_from(v.at("state").get<std::string>());
  j.progress = v.at("progress").get<double>();
  j.stage = v.at("stage").get<std::string>();
  j.error = v.at("error").get<std::string>();
  j.song_name = v.at("song_name").get<std::string>();
  j.song_file = v.at("song_file").get<std::string>();
  j.motions = v.at("motions").get<std::string>();
  j.seed = v.at("seed").get<std::uint32_t>();
  j.variations = v.at("variations").get<int>();
  j.min_bpm = v.value("min_bpm", j.min_bpm);  // jobs stored before the range was asked for have the defaults
  j.max_bpm = v.value("max_bpm", j.max_bpm);
  j.song_s = v.at("song_s").get<double>();
  j.created = v.at("created").get<double>();
  j.finished = v.at("finished").get<double>();
  j.interrupted = v.value("interrupted", 0);
  return j;
}

}  // namespace

JobStore::JobStore(fs::path root) : jobs_(std::move(root) / "jobs") {
  std::error_code ec;
  fs::create_directories(jobs_, ec);
  if (ec || !fs::is_directory(jobs_)) throw InputError(jobs_.string() + ": cannot create the job folder: " + ec.message());
}

std::string JobStore::new_id() {
  std::random_device rd;  // /dev/urandom (getrandom) on Linux
  static const char* hex = "0123456789abcdef";
  std::string id;
  for (int i = 0; i < 4; ++i) {
    const std::uint32_t r = rd();
    for (int k = 0; k < 8; ++k) id += hex[(r >> (4 * k)) & 15];
  }
  return id;
}

bool JobStore::valid_id(const std::string& id) {
  return id.size() == 32 && std::all_of(id.begin(), id.end(), [](char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'); });
}

void JobStore::save(const JobRecord& job) const {
  const std::string text = to_json(job).dump(1);
  write_file_atomically((dir(job.id) / "job.json").string(), [&](std::ostream& o) { o << text << '\n'; });
}

std::vector<JobRecord> JobStore::load_all() const {
  std::vector<JobRecord> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(jobs_, ec)) {
    const std::string id = e.path().filename().string();
    if (!e.is_directory() || !valid_id(id)) continue;
    std::ifstream in(e.path() / "job.json");
    try {
      if (!in) throw InputError("no job.json");
      JobRecord j = from_json(json::parse(in));
      if (j.id != id) throw InputError("job.json names another job");
      out.push_back(std::move(j));
    } catch (const std::exception&) {
      remove(id);  // an upload interrupted before its job was recorded
    }
  }
  std::sort(out.begin(), out.end(), [](const JobRecord& a, const JobRecord& b) { return a.created < b.created; });
  return out;
}

void JobStore::remove(const std::string& id) const {
  if (!valid_id(id)) return;
  std::error_code ec;
  fs::remove_all(dir(id), ec);
}

}  // namespace d2m::serve
