#include "builtin_files.hpp"

#include <cstdio>
#include <filesystem>

#include "offline/motion/motion_analysis.hpp"
#include "offline/motion/motion_db_builder.hpp"
#include "offline/plots/motion_plot.hpp"
#include "offline/motion/motion_library.hpp"
#include "rt/core/error.hpp"
#include "rt/motion/bvh_writer.hpp"
#include "rt/motion/motion_db.hpp"

namespace d2m::cli {
namespace fs = std::filesystem;

void ensure_dir(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError(dir + ": cannot create folder: " + ec.message());
}

void write_builtin(const std::string& dir, bool plot) {
  ensure_dir(dir);
  const auto clips = builtin_clips();
  for (const auto& c : clips) write_bvh_file((fs::path(dir) / (c.clip.name + ".bvh")).string(), c.clip);
  const MotionDatabase db = build_motion_db(clips);
  const std::string db_path = (fs::path(dir) / "builtin.d2mdb").string();
  save_motion_db(db_path, db);
  size_t keys = 0;
  double seconds = 0;
  for (const auto& c : db.clips) keys += c.keyframes.size(), seconds += c.frames / c.fps;
  std::printf("built-in library: %zu clips, %.0f s, %zu keyframes, %zu transitions -> %s\n", db.clips.size(), seconds,
              keys, db.transitions.size(), db_path.c_str());
  if (plot) {
    const auto& first = clips.front().clip;
    const std::string png = (fs::path(dir) / (first.name + "_motion.png")).string();
    plot_motion_analysis(analyze_motion(first, first.fps()), first.fps(), first.name, png);
    std::printf("motion analysis figure -> %s\n", png.c_str());
  }
}


}  // namespace d2m::cli
