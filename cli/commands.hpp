#pragma once
// Each subcommand registers itself on the d2m app; its callback throws InputError for bad input.
#include <CLI/CLI.hpp>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>

#include "rt/core/error.hpp"
#include "viewer/look.hpp"

namespace d2m::cli {

inline constexpr const char* kVersion = "d2m 0.1.0";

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

// --look: the viewer's lighting and floor.
inline viewer::Look parse_look(const std::string& s) {
  if (s == "studio") return viewer::Look::Studio;
  if (s == "stage") return viewer::Look::Stage;
  throw InputError("--look \"" + s + "\" is not a look: use studio or stage");
}

// --background: a colour name, #rrggbb, or transparent (alpha 0). The default is a dark slate for the
// studio look and near black for the stage, where the floor's pool of light fades into it.
inline std::array<float, 4> parse_background(const std::string& s, viewer::Look look = viewer::Look::Studio) {
  if (s == "default") return look == viewer::Look::Stage ? std::array<float, 4>{0.012f, 0.012f, 0.018f, 1.0f} : std::array<float, 4>{0.09f, 0.10f, 0.13f, 1.0f};
  if (s == "transparent") return {0.0f, 0.0f, 0.0f, 0.0f};
  if (s == "black") return {0, 0, 0, 1};
  if (s == "white") return {1, 1, 1, 1};
  if (s == "green") return {0, 1, 0, 1};  // chroma key
  if (s == "blue") return {0, 0, 1, 1};
  unsigned v = 0;
  int used = 0;
  if (s.size() == 7 && s[0] == '#' && std::sscanf(s.c_str() + 1, "%6x%n", &v, &used) == 1 && used == 6)
    return {((v >> 16) & 255) / 255.0f, ((v >> 8) & 255) / 255.0f, (v & 255) / 255.0f, 1.0f};
  throw InputError("--background \"" + s + "\" is not a colour: use default, transparent, black, white, green, blue or #rrggbb");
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
void add_beat_network(CLI::App& app);
void add_serve(CLI::App& app);
void add_serve_job(CLI::App& app);
void add_latency(CLI::App& app);

}  // namespace d2m::cli
