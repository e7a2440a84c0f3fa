#pragma once
// Each subcommand registers itself on the d2m app; its callback throws InputError for bad input.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <string>

namespace d2m::cli {

inline std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

// A number in [lo, hi] and finite: CLI::Range alone lets NaN through (every comparison with it is false).
inline CLI::Validator finite_range(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& s) -> std::string {
        double v = 0;
        if (!CLI::detail::lexical_cast(s, v) || !std::isfinite(v) || v < lo || v > hi)
          return "must be a number from " + num(lo) + " to " + num(hi) + ", not " + s;
        return {};
      },
      "FLOAT in [" + num(lo) + " - " + num(hi) + "]");
}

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
void add_serve(CLI::App& app);

}  // namespace d2m::cli
