#include "dance_job.hpp"

#include <ostream>

#include "offline/formats/analysis_json.hpp"
#include "offline/dance/dance_synthesis.hpp"
#include "offline/motion/motion_analysis.hpp"
#include "offline/plots/motion_plot.hpp"
#include "offline/music/music_analysis.hpp"
#include "offline/plots/music_plot.hpp"
#include "rt/core/atomic_file.hpp"
#include "rt/motion/bvh_export.hpp"
#include "rt/motion/humanoid_clip.hpp"
#include "rt/motion/bvh_writer.hpp"

namespace d2m::serve {
namespace fs = std::filesystem;

void run_dance_job(const DanceJobInput& in, const std::function<void(double, const char*)>& progress) {
  // Progress shares, a rough guide for the bar (not measured): the analysis half, the dances 30 %, the figures the rest.
  progress(0.0, "analysis");
  BarPointerConfig tracker;
  tracker.min_bpm = in.min_bpm, tracker.max_bpm = in.max_bpm;
  const MusicAnalysis music = analyze_music((in.dir / in.song_file).string(), [&](double f) { progress(0.5 * f, "analysis"); }, tracker);
  const std::string analysis = analysis_json(music).dump();
  write_file_atomically((in.dir / "analysis.json").string(), [&](std::ostream& o) { o << analysis << '\n'; });
  const double per_dance = 0.3 / in.variations;
  MotionClip first;
  for (int v = 0; v < in.variations; ++v) {
    progress(0.5 + per_dance * v, "synthesis");
    DanceOptions opt;
    opt.seed = in.seed + static_cast<std::uint32_t>(v);
    Dance dance = synthesize_dance(*in.db, music, opt);
    const std::string k = std::to_string(v + 1);
    progress(0.5 + per_dance * (v + 0.8), "writing");
    // Downloads are on the canonical humanoid, as d2m dance writes by default: they import alike whatever the rig.
    write_bvh_file((in.dir / ("dance-" + k + ".bvh")).string(), export_clip(humanoid_clip(dance.motion)));
    const std::string report = dance_report_json(*in.db, music, dance);
    write_file_atomically((in.dir / ("report-" + k + ".json")).string(), [&](std::ostream& o) { o << report << '\n'; });
    if (v == 0) first = std::move(dance.motion);
  }
  progress(0.8, "figures");
  const fs::path figures = in.dir / "figures";
  fs::create_directories(figures);
  plot_music_analysis(music, figures.string());
  plot_motion_analysis(analyze_motion(first, first.fps()), first.fps(), "the dance: Weight Effort and keyframes",
                       (figures / "motion.png").string());
  progress(1.0, "done");
}

}  // namespace d2m::serve
