// d2m motion-plot: the paper's Fig. 1 for one clip.
#include <cstdio>
#include <optional>

#include "commands.hpp"
#include "offline/formats/bvh_reader.hpp"
#include "offline/motion/motion_analysis.hpp"
#include "offline/plots/motion_plot.hpp"

namespace d2m::cli {

void add_motion_plot(CLI::App& app) {
  auto* cmd = app.add_subcommand("motion-plot", "Plot Weight Effort, keyframes and intensity of a BVH clip as PNG");
  static std::string in, out;
  static std::optional<double> fps;
  cmd->add_option("clip", in, "BVH file")->required();
  cmd->add_option("-o,--output", out, "Output PNG")->required();
  cmd->add_option("--fps", fps, "True frame rate (the salsa files say 120 but are 60)")->check(finite_range(1.0, 10000.0));
  cmd->callback([] {
    MotionClip clip = read_bvh_file(in);
    if (fps) clip.frame_time = 1.0 / *fps;
    const auto a = analyze_motion(clip, clip.fps());
    plot_motion_analysis(a, clip.fps(), clip.name, out);
    std::printf("%s: %zu keyframes in %.2f s (%.2f/s) -> %s\n", clip.name.c_str(), a.keyframes.size(), clip.duration_s(),
                a.keyframes.size() / clip.duration_s(), out.c_str());
  });
}

}  // namespace d2m::cli
