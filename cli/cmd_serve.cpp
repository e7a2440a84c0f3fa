// d2m serve: the web application. Stops cleanly on SIGINT and SIGTERM; jobs still running then are run
// again at the next start.
#include <pthread.h>
#include <signal.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <thread>

#include "commands.hpp"
#include "viewer/character.hpp"
#include "stage_commands.hpp"
#include "offline/serve/http_server.hpp"

namespace d2m::cli {

namespace {
std::string default_data_dir() {
  if (const char* x = std::getenv("XDG_DATA_HOME"); x && *x) return std::string(x) + "/d2m/serve";
  if (const char* h = std::getenv("HOME"); h && *h) return std::string(h) + "/.local/share/d2m/serve";
  return "d2m-serve";
}
}  // namespace

void add_serve(CLI::App& app) {
  auto* cmd = app.add_subcommand("serve", stage_about("serve"));
  static serve::ServeOptions opt;
  opt.data_dir = default_data_dir();
  cmd->add_option("--host", opt.host, "Address to listen on")->capture_default_str();
  cmd->add_option("--port", opt.port, "Port (0: any free port, printed)")->check(CLI::Range(0, 65535))->capture_default_str();
  cmd->add_option("--data", opt.data_dir, "Folder for jobs and their files (kept across restarts)")->capture_default_str();
  cmd->add_option("--motions", opt.motions, "Motion libraries to offer (.d2mdb, BVH folder or file); the built-in one is always offered");
  cmd->add_option("--workers", opt.workers, "Jobs run at once (default: one per core)")->check(CLI::Range(1, 256));
  cmd->add_option("--max-upload-mb", opt.max_upload_mb, "Largest upload accepted")->check(finite_range(0.01, 4096))->capture_default_str();
  cmd->add_option("--max-song-s", opt.max_song_s, "Longest song accepted, in seconds")->check(finite_range(1, 3600))->capture_default_str();
  cmd->add_option("--max-queue", opt.max_queue, "Jobs waiting at most; more uploads get 429")->check(CLI::Range(1, 100000))->capture_default_str();
  cmd->add_option("--job-timeout-s", opt.job_timeout_s, "A job still running after this long is stopped and fails")
      ->check(finite_range(1, 86400))
      ->capture_default_str();
  cmd->add_option("--three", opt.three_dir, "three.js folder (Debian's libjs-three)")->capture_default_str();
  cmd->add_option("--three-vrm", opt.three_vrm_dir, "@pixiv/three-vrm 0.x package folder, for avatars on the page (scripts/setup.sh installs it)")->capture_default_str();
  opt.character = viewer::CharacterModel::default_path();
  // The default is named, not printed: its path depends on where d2m is installed or built.
  cmd->add_option("--character", opt.character, "The page's character: a .glb skinned to the canonical humanoid (default: the built-in mannequin)");
  cmd->callback([] {
    // Signals go to one watcher thread, which stops the server; every other thread keeps them blocked.
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &set, nullptr);
    std::thread watcher([set] {
      int sig = 0;
      sigwait(&set, &sig);
      serve::stop_server();
    });
    watcher.detach();
    opt.job_exe = executable_beside("d2m");  // the jobs run d2m serve-job: the offline commands' executable
    serve::run_server(opt, [](const std::string& url) {
      std::printf("d2m serve: listening on %s (data in %s)\n", url.c_str(), opt.data_dir.c_str());
      std::fflush(stdout);
    });
    std::printf("d2m serve: stopped\n");
    std::fflush(stdout);
    // Running jobs are not waited for: they are run again at the next start, and every result file is
    // written atomically, so none is left half-written.
    std::_Exit(0);
  });
}

}  // namespace d2m::cli
