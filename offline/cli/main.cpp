// d2m: one command, many subcommands. Exit codes: 0 ok, 2 bad usage or bad input, 1 internal failure.
#include <cstdio>
#include <exception>

#include "commands.hpp"
#include "rt/core/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{"d2m: makes a 3D character dance to music, live or offline"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "d2m 0.1.0");
  d2m::cli::add_motion_db(app);
  d2m::cli::add_motion_plot(app);
  d2m::cli::add_builtin_library(app);
  d2m::cli::add_demo(app);
  d2m::cli::add_beats(app);
  d2m::cli::add_demo_song(app);
  d2m::cli::add_analyze(app);
  d2m::cli::add_dance(app);
  d2m::cli::add_live(app);
  d2m::cli::add_play(app);
  d2m::cli::add_devices(app);
  d2m::cli::add_view(app);
  d2m::cli::add_rhythm_model(app);
  d2m::cli::add_serve(app);
  d2m::cli::add_serve_job(app);
  d2m::cli::add_latency(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  } catch (const d2m::InputError& e) {
    std::fprintf(stderr, "d2m: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "d2m: internal error: %s\n", e.what());
    return 1;
  }
  return 0;
}
