#include "http_server.hpp"

#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <regex>
#include <thread>

#include "job_runner.hpp"
#include "job_store.hpp"
#include "motion_catalogue.hpp"
#include "offline/music/bar_beat_tracker.hpp"
#include "rt/audio/audio_file.hpp"
#include "rt/core/error.hpp"
#include "rt/core/executable_path.hpp"
#include "web_assets.hpp"

// Last: glibc's <resolv.h>, which httplib includes, defines a macro `_res` that Eigen uses as a name.
#include <httplib.h>

namespace d2m::serve {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::atomic<httplib::Server*> g_server{nullptr};

void reply(httplib::Response& res, int status, const json& body) {
  res.status = status;
  res.set_content(body.dump(), "application/json");
}
void fail(httplib::Response& res, int status, const std::string& why) { reply(res, status, {{"error", why}}); }

// The stored song keeps a short extension of the uploaded name (libsndfile looks at the content, the
// browser at the type); anything else in the name stays out of every path.
std::string safe_extension(const std::string& filename) {
  std::string ext = fs::path(filename).extension().string();
  if (!ext.empty()) ext.erase(0, 1);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  const bool ok = !ext.empty() && ext.size() <= 5 && std::all_of(ext.begin(), ext.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)); });
  return ok ? ext : "bin";
}

std::string printable(const std::string& s) {
  std::string out;
  for (unsigned char c : s)
    if (c >= 0x20 && c != 0x7f && out.size() < 200) out += static_cast<char>(c);
  return out;
}

std::string display_name(const std::string& filename) {
  const std::string out = printable(fs::path(filename).filename().string());
  return out.empty() ? "song" : out;
}

std::string mime_for(const std::string& name) {
  const std::string ext = fs::path(name).extension().string();
  if (ext == ".wav") return "audio/wav";
  if (ext == ".flac") return "audio/flac";
  if (ext == ".ogg" || ext == ".oga") return "audio/ogg";
  if (ext == ".mp3") return "audio/mpeg";
  if (ext == ".m4a" || ext == ".aac" || ext == ".mp4") return "audio/mp4";
  if (ext == ".opus" || ext == ".webm") return "audio/webm";
  if (ext == ".aif" || ext == ".aiff") return "audio/aiff";
  if (ext == ".bvh") return "text/plain; charset=utf-8";
  if (ext == ".json") return "application/json";
  if (ext == ".png") return "image/png";
  return "application/octet-stream";
}

// Streams a file; httplib cuts it to the request's Range (206) from the length given here.
bool serve_file(httplib::Response& res, const fs::path& path, const std::string& mime) {
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  if (ec || !fs::is_regular_file(path)) return false;
  auto in = std::make_shared<std::ifstream>(path, std::ios::binary);
  if (!*in) return false;
  res.set_content_provider(static_cast<size_t>(size), mime, [in](size_t offset, size_t length, httplib::DataSink& sink) {
    char buf[64 * 1024];
    in->clear();
    in->seekg(static_cast<std::streamoff>(offset));
    while (length > 0) {
      const size_t n = std::min(length, sizeof buf);
      in->read(buf, static_cast<std::streamsize>(n));
      const auto got = static_cast<size_t>(in->gcount());
      if (got == 0 || !sink.write(buf, got)) return false;
      length -= got;
    }
    return true;
  });
  return true;
}

json job_json(const JobRecord& j, int queue_position) {
  json o = {{"id", j.id},
            {"state", to_string(j.state)},
            {"progress", j.progress},
            {"stage", j.stage},
            {"queue_position", queue_position},
            {"error", j.error.empty() ? json(nullptr) : json(j.error)},
            {"song_name", j.song_name},
            {"song_s", j.song_s},
            {"motions", j.motions},
            {"seed", j.seed},
            {"variations", j.variations},
            {"min_bpm", j.min_bpm},
            {"max_bpm", j.max_bpm},
            {"created", j.created},
            {"page_url", "/jobs/" + j.id}};
  const std::string base = "/api/jobs/" + j.id;
  o["song_url"] = base + "/song";
  if (j.state == JobState::done) {
    json files = {{"analysis", base + "/analysis.json"}, {"dances", json::array()}, {"reports", json::array()}};
    for (int k = 1; k <= j.variations; ++k) {
      files["dances"].push_back(base + "/dance-" + std::to_string(k) + ".bvh");
      files["reports"].push_back(base + "/report-" + std::to_string(k) + ".json");
    }
    json figs = json::array();
    for (const char* f : {"motion", "similarity", "time_lag", "time_lag_filtered", "repetitions", "onsets"})
      figs.push_back({{"name", f}, {"url", base + "/figures/" + f + ".png"}});
    files["figures"] = figs;
    o["files"] = files;
  }
  return o;
}

// Opens the upload as the analysis will, so that a song it would refuse (not audio, cut short, too
// long) is refused now with the CLI's reason instead of failing later in the queue. The samples are not
// decoded here (that would double the decoding time before the job starts); a damaged sample further
// in fails the job, with its reason.
double check_song(const std::string& path, double max_song_s) {
  const AudioFileReader r(path, 11025);
  const double seconds = r.duration_s();
  if (seconds > max_song_s) {
    char b[160];
    std::snprintf(b, sizeof b, "the song is %.0f s long; this server takes songs up to %.0f s (--max-song-s)", seconds, max_song_s);
    throw InputError(b);
  }
  return seconds;
}

}  // namespace

void stop_server() {
  if (httplib::Server* s = g_server.load()) s->stop();
}

void run_server(const ServeOptions& opt, const std::function<void(const std::string&)>& on_listening) {
  const JobStore store(opt.data_dir);
  const MotionCatalogue catalogue(opt.motions, (std::filesystem::path(opt.data_dir) / "libraries").string());
  const int workers = opt.workers > 0 ? opt.workers : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const std::string exe = opt.job_exe.empty() ? executable_path().string() : opt.job_exe;
  if (exe.empty()) throw InputError("cannot find the d2m binary to run jobs with (/proc/self/exe)");
  JobRunner runner(store, catalogue, workers, static_cast<size_t>(opt.max_queue), exe, opt.job_timeout_s);
  const int resumed = runner.resume();
  if (resumed > 0) std::printf("d2m serve: %d interrupted job%s queued again\n", resumed, resumed == 1 ? "" : "s");

  httplib::Server svr;
  const auto max_bytes = static_cast<size_t>(opt.max_upload_mb * 1024 * 1024);
  svr.set_payload_max_length(max_bytes);
  svr.set_read_timeout(60);
  svr.set_error_handler([&](const httplib::Request&, httplib::Response& res) {
    if (!res.body.empty()) return;
    if (res.status == 413) {
      char b[120];
      std::snprintf(b, sizeof b, "the upload is over this server's limit of %g MB (--max-upload-mb)", opt.max_upload_mb);
      fail(res, 413, b);
    } else if (res.status == 404) {
      fail(res, 404, "not found");
    } else {
      fail(res, res.status, "HTTP error " + std::to_string(res.status));
    }
  });
  svr.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr ep) {
    std::string what = "internal error";
    try {
      std::rethrow_exception(ep);
    } catch (const std::exception& e) {
      what += std::string(": ") + e.what();
    } catch (...) {
    }
    fail(res, 500, what);
  });

  // The page and its three.js (Debian's libjs-three, served from disk: nothing from the internet).
  for (const auto& asset : web_assets()) {
    const std::string type = asset.path.ends_with(".js") ? "text/javascript" : asset.path.ends_with(".css") ? "text/css" : "text/html; charset=utf-8";
    const std::string body(asset.body);
    svr.Get(std::string(asset.path), [body, type](const httplib::Request&, httplib::Response& res) { res.set_content(body, type); });
    if (asset.path == "/index.html") {
      svr.Get("/", [body](const httplib::Request&, httplib::Response& res) { res.set_content(body, "text/html; charset=utf-8"); });
      svr.Get(R"(/jobs/[0-9a-f]{32})", [body](const httplib::Request&, httplib::Response& res) {
        res.set_content(body, "text/html; charset=utf-8");
      });
    }
  }
  const bool have_three = fs::is_regular_file(fs::path(opt.three_dir) / "build" / "three.module.js");
  if (have_three) svr.set_mount_point("/vendor/three", opt.three_dir);
  else std::fprintf(stderr, "d2m serve: no three.js in %s (install libjs-three): the page will show no viewer\n", opt.three_dir.c_str());

  // three-vrm, for the avatars a user picks on the page (read in their browser): served from where npm
  // put it, never copied into the project.
  std::string three_vrm_url;
  if (std::error_code ec; fs::is_regular_file(fs::path(opt.three_vrm_dir) / "lib" / "three-vrm.module.js", ec)) {
    svr.set_mount_point("/vendor/three-vrm", opt.three_vrm_dir);
    three_vrm_url = "/vendor/three-vrm/lib/three-vrm.module.js";
  } else {
    std::fprintf(stderr, "d2m serve: no three-vrm in %s (scripts/setup.sh installs @pixiv/three-vrm): the page will offer no avatar of your own\n",
                 opt.three_vrm_dir.c_str());
  }

  // The character the page dresses the dance in: the native viewer's default, from disk.
  std::string character_url;
  if (std::error_code ec; !opt.character.empty() && fs::is_regular_file(opt.character, ec)) {
    const fs::path c(opt.character);
    svr.set_mount_point("/characters", c.parent_path().string());
    character_url = "/characters/" + c.filename().string();
  }
  svr.Get("/api/health", [&, character_url, three_vrm_url](const httplib::Request&, httplib::Response& res) {
    reply(res, 200, {{"status", "ok"}, {"character", character_url}, {"three_vrm", three_vrm_url}, {"workers", runner.workers()}, {"running", runner.running()}, {"queued", runner.queued()},
                     {"max_queue", opt.max_queue}, {"max_upload_mb", opt.max_upload_mb}, {"max_song_s", opt.max_song_s},
                     {"max_variations", opt.max_variations}, {"formats", readable_audio_formats()}, {"viewer", have_three}});
  });
  svr.Get("/api/motions", [&](const httplib::Request&, httplib::Response& res) {
    json list = json::array();
    for (const auto& e : catalogue.entries())
      list.push_back({{"name", e.name}, {"clips", e.db.clips.size()}, {"seconds", std::round(e.seconds)},
                      {"default", &e == &catalogue.fallback()}});
    reply(res, 200, list);
  });

  svr.Post("/api/jobs", [&](const httplib::Request& req, httplib::Response& res) {
    if (!req.is_multipart_form_data() || !req.has_file("audio"))
      return fail(res, 400, "send multipart/form-data with the song in a part named audio");
    if (runner.queued() >= static_cast<size_t>(opt.max_queue)) {
      res.set_header("Retry-After", "30");
      return fail(res, 429, "the queue is full; try again in a little while");
    }
    const auto audio = req.get_file_value("audio");
    JobRecord job;
    job.motions = req.has_file("motions") ? req.get_file_value("motions").content : catalogue.fallback().name;
    if (!catalogue.find(job.motions)) return fail(res, 400, "no motion library named " + printable(job.motions) + " (see /api/motions)");
    try {
      if (req.has_file("seed")) {
        const std::string s = req.get_file_value("seed").content;
        size_t used = 0;
        const long long v = s.empty() ? -1 : std::stoll(s, &used);
        if (used != s.size() || v < 0 || v > 4294967295LL) throw std::invalid_argument(s);
        job.seed = static_cast<std::uint32_t>(v);
      }
      if (req.has_file("variations")) {
        const std::string s = req.get_file_value("variations").content;
        size_t used = 0;
        const int v = std::stoi(s, &used);
        if (used != s.size() || v < 1 || v > opt.max_variations) throw std::out_of_range(s);
        job.variations = v;
      }
    } catch (const std::exception&) {
      return fail(res, 400, "seed must be a whole number from 0 to 4294967295 and variations from 1 to " + std::to_string(opt.max_variations));
    }
    // The tempo range, optional: numbers in bpm (an empty field is the default, as a form sends it).
    for (auto [part, value] : {std::pair{"min_bpm", &job.min_bpm}, std::pair{"max_bpm", &job.max_bpm}}) {
      if (!req.has_file(part)) continue;
      const std::string s = req.get_file_value(part).content;
      if (s.empty()) continue;
      size_t used = 0;
      double v = std::nan("");
      try {
        v = std::stod(s, &used);
      } catch (const std::exception&) {
      }
      if (used != s.size() || !std::isfinite(v)) return fail(res, 400, std::string(part) + " must be a number of beats per minute, not " + printable(s));
      *value = v;
    }
    if (const std::string why = tempo_range_problem(job.min_bpm, job.max_bpm); !why.empty()) return fail(res, 400, "min_bpm / max_bpm: " + why);
    job.id = JobStore::new_id();
    job.song_name = display_name(audio.filename);
    job.song_file = "song." + safe_extension(audio.filename);
    const fs::path dir = store.dir(job.id);
    const fs::path song = dir / job.song_file;
    try {
      fs::create_directories(dir);
      {
        std::ofstream out(song, std::ios::binary);
        out.write(audio.content.data(), static_cast<std::streamsize>(audio.content.size()));
        if (!out.flush()) throw std::runtime_error("cannot store the upload (disk full?)");
      }
      job.song_s = check_song(song.string(), opt.max_song_s);
    } catch (const std::exception& e) {
      // The reason names the uploaded file, never the server's path.
      store.remove(job.id);
      std::string why = e.what();
      if (const auto p = why.find(song.string()); p != std::string::npos) why.replace(p, song.string().size(), job.song_name);
      const int status = dynamic_cast<const NotAudioError*>(&e) ? 415 : dynamic_cast<const InputError*>(&e) ? 400 : 500;
      return fail(res, status, why);
    }
    const std::string id = job.id;
    if (!runner.submit(std::move(job))) {
      store.remove(id);
      res.set_header("Retry-After", "30");
      return fail(res, 429, "the queue is full; try again in a little while");
    }
    reply(res, 202, {{"id", id}, {"status_url", "/api/jobs/" + id}, {"page_url", "/jobs/" + id}});
  });

  svr.Get(R"(/api/jobs/([0-9a-f]{32}))", [&](const httplib::Request& req, httplib::Response& res) {
    const std::string id = req.matches[1];
    const auto job = runner.get(id);
    if (!job) return fail(res, 404, "no such job");
    reply(res, 200, job_json(*job, runner.queue_position(id)));
  });

  // Result files: the names are fixed by the pattern; nothing the client sends becomes a path.
  svr.Get(R"(/api/jobs/([0-9a-f]{32})/(song|analysis\.json|(dance|report)(-([1-9][0-9]?))?\.(bvh|json)|figures/([a-z_]+)\.png))",
          [&](const httplib::Request& req, httplib::Response& res) {
            const std::string id = req.matches[1], what = req.matches[2];
            const auto job = runner.get(id);
            if (!job) return fail(res, 404, "no such job");
            fs::path file;
            std::string mime;
            if (what == "song") {
              file = store.dir(id) / job->song_file;
              mime = mime_for(job->song_file);
            } else {
              if (job->state != JobState::done) return fail(res, 404, std::string("the job is ") + to_string(job->state) + ", not done");
              const std::string kind = req.matches[3], ext = req.matches[6], k = req.matches[5].length() ? req.matches[5].str() : "1";
              if (what == "analysis.json") file = store.dir(id) / what;
              else if (what.starts_with("figures/")) file = store.dir(id) / what;
              else if ((kind == "dance" && ext == "bvh") || (kind == "report" && ext == "json")) file = store.dir(id) / (kind + "-" + k + "." + ext);
              else return fail(res, 404, "not found");
              mime = mime_for(file.string());
              if (kind == "dance") {
                std::string stem = fs::path(job->song_name).stem().string();
                for (char& c : stem)
                  if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
                res.set_header("Content-Disposition", "attachment; filename=\"" + stem + "-dance-" + k + ".bvh\"");
              }
            }
            if (!serve_file(res, file, mime)) return fail(res, 404, "no such file in this job");
          });

  const int port = opt.port == 0 ? svr.bind_to_any_port(opt.host) : (svr.bind_to_port(opt.host, opt.port) ? opt.port : -1);
  if (port < 0) throw InputError("cannot listen on " + opt.host + ":" + std::to_string(opt.port) + " (in use, or not an address of this machine)");
  g_server = &svr;
  on_listening("http://" + opt.host + ":" + std::to_string(port) + "/");
  svr.listen_after_bind();
  g_server = nullptr;
}

}  // namespace d2m::serve
