#pragma once
// Each subcommand registers itself on the d2m app; its callback throws InputError for bad input.
#include <CLI/CLI.hpp>

namespace d2m::cli {

void add_motion_db(CLI::App& app);
void add_motion_plot(CLI::App& app);
void add_builtin_library(CLI::App& app);
void add_demo(CLI::App& app);
void add_beats(CLI::App& app);
void add_demo_song(CLI::App& app);
void add_analyze(CLI::App& app);
void add_dance(CLI::App& app);
void add_live(CLI::App& app);
void add_play(CLI::App& app);
void add_devices(CLI::App& app);
void add_view(CLI::App& app);
void add_rhythm_model(CLI::App& app);

}  // namespace d2m::cli
