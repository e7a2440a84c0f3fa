#pragma once
// `d2m serve`: the paper's web application (section 7). An upload form, a job per song run by a bounded
// worker pool, and a page that plays the dance with the song; the JSON API below is what the page uses.
//   POST /api/jobs                multipart: audio, optional motions, seed, variations -> 202 {id, status_url}
//   GET  /api/jobs/ID             state, progress, queue position, error
//   GET  /api/jobs/ID/dance.bvh   (dance-K.bvh, report.json, report-K.json, analysis.json,
//                                  figures/NAME.png, song with range requests)
//   GET  /api/health, /api/motions
#include <functional>
#include <string>
#include <vector>

namespace d2m::serve {

struct ServeOptions {
  std::string host = "127.0.0.1";
  int port = 8080;                 // 0: any free port (printed)
  std::string data_dir;            // jobs live in DATA/jobs
  std::vector<std::string> motions;
  int workers = 0;                 // 0: one per core
  double max_upload_mb = 100;
  double max_song_s = 600;
  int max_queue = 32;
  int max_variations = 8;
  double job_timeout_s = 900;     // a job still running then is stopped and failed
  std::string job_exe;            // the d2m binary that runs jobs (`serve-job`); empty: this one
  std::string three_dir = "/usr/share/javascript/three";  // Debian's libjs-three
  // @pixiv/three-vrm 0.x (npm; scripts/setup.sh installs it here), for the page's VRM avatars
  std::string three_vrm_dir = "/usr/local/share/d2m/npm/node_modules/@pixiv/three-vrm";
  std::string character;          // the page's character (.glb), served as /characters/NAME; empty: none
};

// Runs until stop() is called from another thread (the signal watcher). `on_listening(url)` is called
// once the socket is bound. Throws InputError for a port or folder it cannot use.
void run_server(const ServeOptions& options, const std::function<void(const std::string&)>& on_listening);
void stop_server();

}  // namespace d2m::serve
