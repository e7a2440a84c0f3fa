// d2m: one command, many subcommands. Exit codes: 0 ok, 2 bad usage or bad input, 1 internal failure.
// The stage commands are listed here and run by d2m-stage (stage_commands.hpp).
#include "commands.hpp"
#include "stage_commands.hpp"

int main(int argc, char** argv) {
  using namespace d2m::cli;
  return run_cli("d2m: makes a 3D character dance to music, live or offline", argc, argv, [argv](CLI::App& app) {
    add_motion_db(app);
    add_motion_plot(app);
    add_builtin_library(app);
    add_stage_command(app, "demo", argv);
    add_beats(app);
    add_demo_song(app);
    add_analyze(app);
    add_dance(app);
    add_stage_command(app, "live", argv);
    add_stage_command(app, "play", argv);
    add_stage_command(app, "devices", argv);
    add_stage_command(app, "view", argv);
    add_rhythm_model(app);
    add_beat_network(app);
    add_stage_command(app, "serve", argv);
    add_serve_job(app);
    add_stage_command(app, "latency", argv);
  });
}
