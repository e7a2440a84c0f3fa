// `d2m serve` against a real HTTP client (cpp-httplib's): a job from upload to every result file, range
// requests on the song, each error status with its reason, a full queue, and a restart with jobs in
// flight. Each test starts its own server on a free port and stops it.
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <thread>

#include "offline/music/demo_song.hpp"
#include "process.hpp"
#include "rt/audio/audio_file.hpp"
#include "synth_audio.hpp"
#include "test_support.hpp"

// Last: glibc's <resolv.h>, which httplib includes, defines a macro `_res` that Eigen uses as a name.
#include <httplib.h>

namespace d2m {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

class Server {
 public:
  Server(const fs::path& dir, const std::string& args, const std::string& tag = "serve") {
    log_ = dir / (tag + ".log");
    proc_ = std::make_unique<test::Process>(std::string(D2M_BINARY) + " serve --port 0 --data " + (dir / "data").string() + " " + args,
                                            log_.string());
    const std::regex listening(R"(listening on http://127\.0\.0\.1:(\d+)/)");
    for (int i = 0; i < 600 && port_ == 0; ++i) {  // a sanitizer build takes seconds to load the libraries
      std::smatch m;
      const std::string text = test::read_text(log_);
      if (std::regex_search(text, m, listening)) port_ = std::stoi(m[1]);
      else if (!proc_->running()) break;
      else std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
  int port() const { return port_; }
  pid_t pid() const { return proc_->pid(); }
  httplib::Client client() const {
    httplib::Client c("127.0.0.1", port_);
    c.set_read_timeout(60);
    return c;
  }
  std::string log() const { return test::read_text(log_); }
  void kill() { proc_->signal(SIGKILL), proc_->wait(10); }
  int stop() {
    proc_->signal(SIGTERM);
    return proc_->wait(20);
  }

 private:
  fs::path log_;
  std::unique_ptr<test::Process> proc_;
  int port_ = 0;
};

std::string file_bytes(const fs::path& p) { return test::read_text(p); }

httplib::Result post_song(httplib::Client& c, const std::string& bytes, const std::string& name, httplib::MultipartFormDataItems extra = {}) {
  extra.push_back({"audio", bytes, name, "audio/wav"});
  return c.Post("/api/jobs", extra);
}

json wait_done(httplib::Client& c, const std::string& id, double timeout_s = 240) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  json j;
  while (std::chrono::steady_clock::now() < end) {
    auto r = c.Get("/api/jobs/" + id);
    if (!r || r->status != 200) return {{"state", "no answer"}};
    j = json::parse(r->body);
    if (j["state"] == "done" || j["state"] == "failed") return j;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return j;
}

// Polls the job until it is in `state`; false after `timeout_s`.
bool wait_state(httplib::Client& c, const std::string& id, const std::string& state, double timeout_s = 10) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    auto r = c.Get("/api/jobs/" + id);
    if (r && r->status == 200 && json::parse(r->body)["state"] == state) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

// The demo song played `times` times over: a job on it takes seconds, long enough to catch it running.
std::string long_song_wav(const fs::path& dir, int times) {
  const DemoSong song = generate_demo_song(DemoSongSpec{});
  std::vector<float> s;
  for (int k = 0; k < times; ++k) s.insert(s.end(), song.samples.begin(), song.samples.end());
  const fs::path p = dir / "long.wav";
  write_wav_mono(p.string(), s, song.rate);
  return file_bytes(p);
}

// The processes the server has started (its jobs), from /proc.
std::vector<pid_t> job_processes(pid_t server) {
  std::vector<pid_t> pids;
  std::error_code ec;
  for (const auto& task : fs::directory_iterator("/proc/" + std::to_string(server) + "/task", ec)) {
    std::ifstream f(task.path() / "children");
    for (pid_t p; f >> p;) pids.push_back(p);
  }
  return pids;
}

// The job process once it runs `d2m serve-job` (just after fork it is still a copy of the server); -1 if
// none within 2 s.
pid_t wait_job_process(pid_t server) {
  for (int i = 0; i < 100; ++i) {
    for (pid_t p : job_processes(server))
      if (test::read_text("/proc/" + std::to_string(p) + "/cmdline").find("serve-job") != std::string::npos) return p;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return -1;
}

bool process_alive(pid_t p) {
  // A zombie has no cmdline left; a live job does.
  return !test::read_text("/proc/" + std::to_string(p) + "/cmdline").empty();
}

std::string demo_song_wav(const fs::path& dir, double seconds = 0) {
  DemoSongSpec spec;
  if (seconds > 0) spec.form.resize(1);
  const DemoSong song = generate_demo_song(spec);
  std::vector<float> s = song.samples;
  if (seconds > 0) s.resize(std::min(s.size(), static_cast<size_t>(seconds * song.rate)));
  const fs::path p = dir / "song.wav";
  write_wav_mono(p.string(), s, song.rate);
  return file_bytes(p);
}

// The form's tempo range reaches the tracker: a bare 90-bpm click track, which the tracker alone takes at
// twice its tempo, is analysed at 90 when the form says 70-130; empty fields are the defaults.
TEST(Serve, ATempoRangeFromTheFormReachesTheTracker) {
  const auto dir = test::temp_dir("serve-tempo");
  Server server(dir, "--workers 1");
  ASSERT_GT(server.port(), 0) << server.log();
  auto c = server.client();
  write_wav_mono((dir / "clicks.wav").string(), test::click_track(90, 20, 0.5, 22050), 22050);
  auto r = post_song(c, file_bytes(dir / "clicks.wav"), "clicks.wav", {{"min_bpm", "70", "", ""}, {"max_bpm", "130", "", ""}});
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 202) << r->body;
  const std::string id = json::parse(r->body)["id"];
  const json job = wait_done(c, id);
  ASSERT_EQ(job["state"], "done") << job.dump();
  EXPECT_EQ(job["min_bpm"], 70.0);
  EXPECT_EQ(job["max_bpm"], 130.0);
  auto a = c.Get("/api/jobs/" + id + "/analysis.json");
  ASSERT_TRUE(a && a->status == 200);
  EXPECT_NEAR(json::parse(a->body)["tempo_bpm"].get<double>(), 90.0, 2.0);
  auto d = post_song(c, file_bytes(dir / "clicks.wav"), "clicks.wav", {{"min_bpm", "", "", ""}, {"max_bpm", "", "", ""}});
  ASSERT_TRUE(d);
  ASSERT_EQ(d->status, 202) << d->body;
  const json defaults = wait_done(c, json::parse(d->body)["id"]);
  EXPECT_EQ(defaults["min_bpm"], 55.0);
  EXPECT_EQ(defaults["max_bpm"], 215.0);
}

TEST(Serve, AJobGoesFromUploadToEveryResultFile) {
  const auto dir = test::temp_dir("serve-job");
  Server server(dir, "--workers 1");
  ASSERT_GT(server.port(), 0) << server.log();
  auto c = server.client();
  const std::string song = demo_song_wav(dir);
  auto r = post_song(c, song, "my song.wav", {{"variations", "2", "", ""}, {"seed", "7", "", ""}});
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 202) << r->body;
  const json posted = json::parse(r->body);
  const std::string id = posted["id"];
  EXPECT_TRUE(std::regex_match(id, std::regex("[0-9a-f]{32}")));
  EXPECT_EQ(posted["status_url"], "/api/jobs/" + id);
  const json job = wait_done(c, id);
  ASSERT_EQ(job["state"], "done") << job.dump();
  EXPECT_EQ(job["progress"], 1.0);
  EXPECT_EQ(job["seed"], 7);
  EXPECT_EQ(job["song_name"], "my song.wav");

  // dance.bvh is variation 1; variation 2 is another dance of the same length.
  auto d = c.Get("/api/jobs/" + id + "/dance.bvh"), d1 = c.Get("/api/jobs/" + id + "/dance-1.bvh"), d2 = c.Get("/api/jobs/" + id + "/dance-2.bvh");
  ASSERT_TRUE(d && d1 && d2);
  ASSERT_EQ(d->status, 200);
  EXPECT_EQ(d->body, d1->body);
  EXPECT_EQ(d->body, file_bytes(dir / "data" / "jobs" / id / "dance-1.bvh"));
  EXPECT_EQ(d->body.rfind("HIERARCHY", 0), 0u);
  EXPECT_NE(d2->body, d1->body);
  EXPECT_NE(d->get_header_value("Content-Disposition").find("my_song-dance-1.bvh"), std::string::npos);
  auto a = c.Get("/api/jobs/" + id + "/analysis.json");
  ASSERT_TRUE(a && a->status == 200);
  const json analysis = json::parse(a->body);
  EXPECT_GT(analysis["beats"].size(), 60u);
  EXPECT_NEAR(analysis["tempo_bpm"].get<double>(), 120.0, 2.0);
  for (const char* f : {"/report.json", "/report-2.json"}) {
    auto rep = c.Get("/api/jobs/" + id + f);
    ASSERT_TRUE(rep && rep->status == 200) << f;
    EXPECT_TRUE(json::parse(rep->body, nullptr, false).is_object()) << f;
  }
  for (const auto& fig : job["files"]["figures"]) {
    auto png = c.Get(fig["url"].get<std::string>());
    ASSERT_TRUE(png && png->status == 200) << fig.dump();
    EXPECT_EQ(png->body.substr(1, 3), "PNG");
    EXPECT_EQ(png->get_header_value("Content-Type"), "image/png");
  }

  // The song, whole and by range: the browser seeks with ranges.
  auto whole = c.Get("/api/jobs/" + id + "/song");
  ASSERT_TRUE(whole && whole->status == 200);
  EXPECT_EQ(whole->body, song);
  EXPECT_EQ(whole->get_header_value("Content-Type"), "audio/wav");
  auto part = c.Get("/api/jobs/" + id + "/song", {{"Range", "bytes=1000-1999"}});
  ASSERT_TRUE(part);
  EXPECT_EQ(part->status, 206);
  EXPECT_EQ(part->body, song.substr(1000, 1000));
  EXPECT_EQ(part->get_header_value("Content-Range"), "bytes 1000-1999/" + std::to_string(song.size()));

  auto h = c.Get("/api/health");
  ASSERT_TRUE(h && h->status == 200);
  EXPECT_EQ(json::parse(h->body)["status"], "ok");
  auto m = c.Get("/api/motions");
  ASSERT_TRUE(m && m->status == 200);
  const json libs = json::parse(m->body);
  ASSERT_EQ(libs.size(), 2u) << libs.dump();
  EXPECT_EQ(libs[0]["name"], "cmu-salsa");  // the shipped capture is the default
  EXPECT_EQ(libs[0]["default"], true);
  EXPECT_EQ(libs[1]["name"], "builtin");
  EXPECT_EQ(job["motions"], "cmu-salsa");
  auto page = c.Get("/jobs/" + id);
  ASSERT_TRUE(page && page->status == 200);
  EXPECT_NE(page->body.find("<canvas id=\"viewer\""), std::string::npos);
  EXPECT_EQ(server.stop(), 0) << server.log();
  fs::remove_all(dir);
}

TEST(Serve, BadRequestsGetTheirStatusAndReason) {
  const auto dir = test::temp_dir("serve-bad");
  Server server(dir, "--workers 1 --max-upload-mb 1 --max-song-s 5");
  ASSERT_GT(server.port(), 0) << server.log();
  auto c = server.client();
  auto expect = [&](httplib::Result r, int status, const std::string& reason) {
    ASSERT_TRUE(r) << reason;
    EXPECT_EQ(r->status, status) << r->body;
    const json body = json::parse(r->body, nullptr, false);
    ASSERT_TRUE(body.is_object()) << r->body;
    EXPECT_NE(body["error"].get<std::string>().find(reason), std::string::npos) << body.dump();
  };
  write_wav_mono((dir / "short.wav").string(), test::click_track(120, 3, 0.5, 22050), 22050);
  const std::string short_wav = file_bytes(dir / "short.wav");
  write_wav_mono((dir / "long.wav").string(), test::click_track(120, 8, 0.5, 22050), 22050);
  expect(post_song(c, std::string(3 << 20, 'x'), "big.wav"), 413, "limit of 1 MB");
  expect(post_song(c, "this is not audio at all", "notes.wav"), 415, "notes.wav: not a readable audio file");
  expect(post_song(c, short_wav.substr(0, short_wav.size() / 2), "cut.wav"), 400, "cut.wav: truncated");
  expect(post_song(c, file_bytes(dir / "long.wav"), "long.wav"), 400, "up to 5 s");
  expect(c.Post("/api/jobs", httplib::MultipartFormDataItems{{"seed", "1", "", ""}}), 400, "a part named audio");
  expect(post_song(c, short_wav, "a.wav", {{"seed", "-3", "", ""}}), 400, "seed must be");
  expect(post_song(c, short_wav, "a.wav", {{"variations", "99", "", ""}}), 400, "variations from 1 to 8");
  expect(post_song(c, short_wav, "a.wav", {{"motions", "../etc", "", ""}}), 400, "no motion library named ../etc");
  expect(post_song(c, short_wav, "a.wav", {{"min_bpm", "130", "", ""}, {"max_bpm", "120", "", ""}}), 400, "not above the slowest");
  expect(post_song(c, short_wav, "a.wav", {{"min_bpm", "120", "", ""}, {"max_bpm", "125", "", ""}}), 400, "too narrow");
  expect(post_song(c, short_wav, "a.wav", {{"max_bpm", "300", "", ""}}), 400, "within 40-240 bpm");
  expect(post_song(c, short_wav, "a.wav", {{"min_bpm", "fast", "", ""}}), 400, "min_bpm must be a number");
  expect(c.Get("/api/jobs/0123456789abcdef0123456789abcdef"), 404, "no such job");
  expect(c.Get("/api/jobs/0123456789abcdef0123456789abcdef/song"), 404, "no such job");
  expect(c.Get("/api/jobs/0123456789ABCDEF0123456789ABCDEF"), 404, "not found");
  expect(c.Get("/api/jobs/..%2F..%2Fjob.json"), 404, "not found");
  expect(c.Get("/api/jobs/0123456789abcdef0123456789abcdef/..%2Fjob.json"), 404, "not found");
  // Nothing refused left a job behind.
  EXPECT_TRUE(fs::is_empty(dir / "data" / "jobs"));
  // A good song after all that is taken, and its unfinished results are not served early.
  auto ok = post_song(c, short_wav, "fine.wav");
  ASSERT_TRUE(ok && ok->status == 202) << (ok ? ok->body : "no answer");
  const std::string id = json::parse(ok->body)["id"];
  EXPECT_EQ(wait_done(c, id)["state"], "done");
  expect(c.Get("/api/jobs/" + id + "/dance-3.bvh"), 404, "no such file");
  fs::remove_all(dir);
}

// The page's VRM avatars need three-vrm from npm: served from the folder --three-vrm names (never from
// the repository), its bundle's address in /api/health; without it, a note at start and an empty address.
TEST(Serve, ThreeVrmIsServedFromWhereItIsInstalledOrSaidToBeMissing) {
  const auto dir = test::temp_dir("serve-three-vrm");
  fs::create_directories(dir / "vrm" / "lib");
  const std::string bundle = "/* a stand-in for three-vrm's UMD bundle */\n";
  test::write_text(dir / "vrm" / "lib" / "three-vrm.module.js", bundle);
  {
    Server server(dir, "--workers 1 --three-vrm " + (dir / "vrm").string(), "with");
    ASSERT_GT(server.port(), 0) << server.log();
    auto c = server.client();
    const json health = json::parse(c.Get("/api/health")->body);
    ASSERT_EQ(health["three_vrm"], "/vendor/three-vrm/lib/three-vrm.module.js") << health.dump();
    auto js = c.Get(health["three_vrm"].get<std::string>());
    ASSERT_TRUE(js && js->status == 200);
    EXPECT_EQ(js->body, bundle);
    EXPECT_EQ(server.log().find("no three-vrm"), std::string::npos) << server.log();
  }
  Server server(dir, "--workers 1 --three-vrm " + (dir / "nowhere").string(), "without");
  ASSERT_GT(server.port(), 0) << server.log();
  auto c = server.client();
  EXPECT_EQ(json::parse(c.Get("/api/health")->body)["three_vrm"], "");
  EXPECT_EQ(c.Get("/vendor/three-vrm/lib/three-vrm.module.js")->status, 404);
  EXPECT_NE(server.log().find("no three-vrm in " + (dir / "nowhere").string()), std::string::npos) << server.log();
  fs::remove_all(dir);
}

TEST(Serve, AFullQueueSays429WithRetryAfter) {
  const auto dir = test::temp_dir("serve-queue");
  Server server(dir, "--workers 1 --max-queue 1");
  ASSERT_GT(server.port(), 0) << server.log();
  auto c = server.client();
  const std::string song = demo_song_wav(dir);
  auto first = post_song(c, song, "one.wav", {{"variations", "4", "", ""}});
  ASSERT_TRUE(first && first->status == 202);
  const std::string id1 = json::parse(first->body)["id"];
  wait_state(c, id1, "running");  // the worker takes it off the queue
  auto second = post_song(c, song, "two.wav");
  ASSERT_TRUE(second && second->status == 202) << second->body;
  const std::string id2 = json::parse(second->body)["id"];
  const json waiting = json::parse(c.Get("/api/jobs/" + id2)->body);
  EXPECT_EQ(waiting["state"], "queued");
  EXPECT_EQ(waiting["queue_position"], 1);
  auto third = post_song(c, song, "three.wav");
  ASSERT_TRUE(third);
  EXPECT_EQ(third->status, 429) << third->body;
  EXPECT_FALSE(third->get_header_value("Retry-After").empty());
  EXPECT_EQ(wait_done(c, id1)["state"], "done");
  EXPECT_EQ(wait_done(c, id2)["state"], "done");
  fs::remove_all(dir);
}

TEST(Serve, JobsInFlightRunAgainAfterACrash) {
  const auto dir = test::temp_dir("serve-restart");
  ASSERT_EQ(test::run_d2m("builtin-library -o " + (dir / "extra").string()).exit_code, 0);
  std::vector<std::string> ids;
  {
    Server server(dir, "--workers 1 --motions " + (dir / "extra").string(), "first");
    ASSERT_GT(server.port(), 0) << server.log();
    auto c = server.client();
    const std::string song = demo_song_wav(dir);
    for (const char* lib : {"builtin", "builtin", "extra"}) {
      auto r = post_song(c, song, std::string(lib) + ".wav", {{"motions", lib, "", ""}, {"variations", "3", "", ""}});
      ASSERT_TRUE(r && r->status == 202) << (r ? r->body : "no answer");
      ids.push_back(json::parse(r->body)["id"]);
    }
    wait_state(c, ids[0], "running");
    server.kill();  // no chance to clean up: a crash or a power cut
  }
  // Back without the "extra" library: the two builtin jobs finish, the third fails with the reason, and
  // the server goes on serving.
  Server again(dir, "--workers 1", "second");
  ASSERT_GT(again.port(), 0) << again.log();
  EXPECT_NE(again.log().find("3 interrupted jobs queued again"), std::string::npos) << again.log();
  auto c = again.client();
  for (int k = 0; k < 2; ++k) {
    const json j = wait_done(c, ids[k]);
    EXPECT_EQ(j["state"], "done") << j.dump();
    auto bvh = c.Get("/api/jobs/" + ids[k] + "/dance-3.bvh");
    ASSERT_TRUE(bvh && bvh->status == 200);
    EXPECT_NE(bvh->body.find("Frames:"), std::string::npos);
  }
  const json failed = wait_done(c, ids[2]);
  EXPECT_EQ(failed["state"], "failed");
  EXPECT_NE(failed["error"].get<std::string>().find("extra is no longer offered"), std::string::npos) << failed.dump();
  auto h = c.Get("/api/health");
  ASSERT_TRUE(h && h->status == 200);
  fs::remove_all(dir);
}

TEST(Serve, AJobThatTakesTheServerDownTwiceFailsInsteadOfLooping) {
  const auto dir = test::temp_dir("serve-crashloop");
  const std::string song = demo_song_wav(dir);
  std::string id;
  for (int round = 0; round < 2; ++round) {
    Server server(dir, "--workers 1", "round" + std::to_string(round));
    ASSERT_GT(server.port(), 0) << server.log();
    auto c = server.client();
    if (round == 0) {
      auto r = post_song(c, song, "crash.wav", {{"variations", "8", "", ""}, {"motions", "builtin", "", ""}});
      ASSERT_TRUE(r && r->status == 202);
      id = json::parse(r->body)["id"];
    }
    ASSERT_TRUE(wait_state(c, id, "running")) << "round " << round;
    server.kill();
  }
  Server server(dir, "--workers 1", "round2");
  ASSERT_GT(server.port(), 0) << server.log();
  auto c = server.client();
  const json j = json::parse(c.Get("/api/jobs/" + id)->body);
  EXPECT_EQ(j["state"], "failed") << j.dump();
  EXPECT_NE(j["error"].get<std::string>().find("stopped twice"), std::string::npos) << j.dump();
  EXPECT_EQ(c.Get("/api/health")->status, 200);
  fs::remove_all(dir);
}

TEST(Serve, AJobWhoseProcessCrashesFailsAloneAndTheServerGoesOn) {
  const auto dir = test::temp_dir("serve-job-crash");
  Server server(dir, "--workers 1");
  ASSERT_GT(server.port(), 0) << server.log();
  auto c = server.client();
  const std::string song = demo_song_wav(dir);
  auto r = post_song(c, song, "crash.wav", {{"variations", "8", "", ""}, {"motions", "builtin", "", ""}});
  ASSERT_TRUE(r && r->status == 202);
  const std::string id = json::parse(r->body)["id"];
  ASSERT_TRUE(wait_state(c, id, "running"));
  const pid_t job = wait_job_process(server.pid());
  ASSERT_GT(job, 0) << "the job runs in a process of its own";
  EXPECT_EQ(job_processes(server.pid()).size(), 1u);
  ::kill(job, SIGSEGV);
  const json j = wait_done(c, id);
  EXPECT_EQ(j["state"], "failed") << j.dump();
  EXPECT_NE(j["error"].get<std::string>().find("crashed (signal 11"), std::string::npos) << j.dump();
  // The server is still there and runs the next job to the end.
  ASSERT_EQ(c.Get("/api/health")->status, 200);
  auto next = post_song(c, demo_song_wav(dir, 12), "next.wav", {{"motions", "builtin", "", ""}});
  ASSERT_TRUE(next && next->status == 202);
  EXPECT_EQ(wait_done(c, json::parse(next->body)["id"])["state"], "done");
  EXPECT_EQ(server.stop(), 0) << server.log();
  fs::remove_all(dir);
}

TEST(Serve, AJobOverItsTimeLimitIsStoppedAndAKilledServerLeavesNoJobBehind) {
  const auto dir = test::temp_dir("serve-job-timeout");
  const std::string song = long_song_wav(dir, 4);
  {
    Server server(dir, "--workers 1 --job-timeout-s 1", "timeout");
    ASSERT_GT(server.port(), 0) << server.log();
    auto c = server.client();
    auto r = post_song(c, song, "slow.wav", {{"variations", "8", "", ""}, {"motions", "builtin", "", ""}});
    ASSERT_TRUE(r && r->status == 202);
    const json j = wait_done(c, json::parse(r->body)["id"]);
    EXPECT_EQ(j["state"], "failed") << j.dump();
    EXPECT_NE(j["error"].get<std::string>().find("longer than 1 s"), std::string::npos) << j.dump();
    EXPECT_TRUE(job_processes(server.pid()).empty());
  }
  Server server(dir, "--workers 1", "killed");
  ASSERT_GT(server.port(), 0) << server.log();
  auto c = server.client();
  auto r = post_song(c, song, "orphan.wav", {{"variations", "8", "", ""}, {"motions", "builtin", "", ""}});
  ASSERT_TRUE(r && r->status == 202);
  ASSERT_TRUE(wait_state(c, json::parse(r->body)["id"], "running"));
  const pid_t job = wait_job_process(server.pid());
  ASSERT_GT(job, 0);
  // SIGKILL reaches the server's process group only; the job, in a group of its own, must go with it.
  server.kill();
  bool gone = false;
  for (int i = 0; i < 250 && !gone; ++i) {
    gone = !process_alive(job);
    if (!gone) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_TRUE(gone) << "job process " << job << " outlived its server";
  fs::remove_all(dir);
}

}  // namespace
}  // namespace d2m
