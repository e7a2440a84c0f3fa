// d2m motion-db build|info: precompute a motion database from BVH clips, and describe one.
#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "offline/motion/motion_library.hpp"
#include "rt/motion/motion_db.hpp"

namespace d2m::cli {
namespace {

nlohmann::ordered_json db_info(const MotionDatabase& db) {
  nlohmann::ordered_json clips = nlohmann::ordered_json::array();
  for (const auto& c : db.clips) {
    const double dur = c.frames / c.fps;
    double mean = 0.0;
    for (float v : c.intensity) mean += v;
    mean = c.intensity.empty() ? 0.0 : mean / static_cast<double>(c.intensity.size());
    clips.push_back({{"name", c.name},
                     {"style", c.style},
                     {"frames", c.frames},
                     {"fps", c.fps},
                     {"duration_s", dur},
                     {"keyframes", c.keyframes.size()},
                     {"keyframe_rate_hz", static_cast<double>(c.keyframes.size()) / dur},
                     {"intensity_mean", mean}});
  }
  return {{"clips", clips},
          {"transitions", db.transitions.size()},
          {"joints", db.skeleton.joints.size()},
          {"feature_joints", db.feature_joints.size()},
          {"thresholds",
           {{"max_pose", db.thresholds.max_pose},
            {"max_velocity", db.thresholds.max_velocity},
            {"max_per_keyframe", db.thresholds.max_per_keyframe}}}};
}

}  // namespace

void add_motion_db(CLI::App& app) {
  auto* db = app.add_subcommand("motion-db", "Build or inspect a motion database (.d2mdb)");
  db->require_subcommand(1);

  auto* build = db->add_subcommand("build", "Analyse BVH clips into a motion database");
  static LibrarySources src;
  static std::string out;
  static ConnectabilityThresholds th;
  build->add_option("inputs", src.paths, "BVH files or folders (searched recursively)")->required();
  build->add_option("-o,--output", out, "Output .d2mdb file")->required();
  build->add_option("--fps", src.fps, "True frame rate of every clip (overrides headers and manifest)")
      ->check(finite_range(1.0, 10000.0));
  build->add_option("--manifest", src.manifest, "JSON manifest with per-clip fps, style and exclusion")
      ->check(CLI::ExistingFile);
  build->add_option("--max-pose", th.max_pose, "Connectability: RMS joint position difference, in skeleton sizes")
      ->capture_default_str();
  build->add_option("--max-velocity", th.max_velocity,
                    "Connectability: RMS joint velocity difference, in skeleton sizes per second")
      ->capture_default_str();
  build->callback([] {
    const auto t0 = std::chrono::steady_clock::now();
    BuildOptions opt;
    opt.thresholds = th;
    const MotionDatabase mdb = build_motion_db(load_clips(src), opt);
    save_motion_db(out, mdb);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    size_t keys = 0;
    for (const auto& c : mdb.clips) keys += c.keyframes.size();
    std::printf("%s: %zu clips, %zu keyframes, %zu transitions, built in %.2f s\n", out.c_str(), mdb.clips.size(), keys,
                mdb.transitions.size(), s);
  });

  auto* info = db->add_subcommand("info", "Describe a motion database");
  static std::string path;
  static bool json = false;
  info->add_option("library", path, ".d2mdb file, a BVH folder, 'builtin' (the procedural dancer) or 'default' (the shipped CMU salsa library)")->required();
  info->add_flag("--json", json, "Print JSON");
  info->callback([] {
    const MotionDatabase mdb = open_motion_library(path);
    const auto j = db_info(mdb);
    if (json) {
      std::printf("%s\n", j.dump(1).c_str());
      return;
    }
    std::printf("%-28s %7s %6s %8s %5s %8s %9s\n", "clip", "frames", "fps", "dur(s)", "keys", "keys/s", "intensity");
    for (const auto& c : j["clips"])
      std::printf("%-28s %7d %6.1f %8.2f %5d %8.2f %9.2f\n", c["name"].get<std::string>().c_str(), c["frames"].get<int>(),
                  c["fps"].get<double>(), c["duration_s"].get<double>(), c["keyframes"].get<int>(),
                  c["keyframe_rate_hz"].get<double>(), c["intensity_mean"].get<double>());
    std::printf("transitions: %zu\n", mdb.transitions.size());
  });
}

}  // namespace d2m::cli
