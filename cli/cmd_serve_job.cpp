// d2m serve-job: one web job, run by `d2m serve` in a process of its own (not listed in --help). It
// prints its progress as lines for the server; an error is one line on stderr and exit 2, like any command.
#include "commands.hpp"
#include "tempo_range.hpp"
#include "offline/serve/dance_job.hpp"
#include "offline/serve/job_process.hpp"
#include "rt/motion/motion_db.hpp"

namespace d2m::cli {

void add_serve_job(CLI::App& app) {
  auto* cmd = app.add_subcommand("serve-job", "One job of d2m serve, in its own process");
  cmd->group("");  // for the server, not for users
  static std::string dir, song, db_file;
  static std::uint32_t seed = 1;
  static int variations = 1;
  cmd->add_option("--dir", dir, "The job's folder")->required();
  cmd->add_option("--song", song, "The song's file name in that folder")->required();
  cmd->add_option("--db", db_file, "The motion library (.d2mdb)")->required();
  cmd->add_option("--seed", seed, "Seed of the first dance");
  cmd->add_option("--variations", variations, "Dances")->check(CLI::Range(1, 64));
  static double min_bpm = BarPointerConfig{}.min_bpm, max_bpm = BarPointerConfig{}.max_bpm;
  add_tempo_range(cmd, min_bpm, max_bpm);
  cmd->callback([] {
    check_tempo_range(min_bpm, max_bpm);
    const MotionDatabase db = load_motion_db(db_file);
    serve::run_dance_job({dir, song, &db, seed, variations, min_bpm, max_bpm},
                         [](double f, const char* stage) { serve::report_job_progress(f, stage); });
  });
}

}  // namespace d2m::cli
