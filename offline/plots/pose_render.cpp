#include "pose_render.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "png_canvas.hpp"

namespace d2m {

void render_filmstrip(const MotionClip& motion, const std::vector<double>& times, const std::string& png_path) {
  const int cell = 300, n = static_cast<int>(times.size());
  PngCanvas c(cell * std::max(1, n), cell + 30, {245, 245, 240});
  const double size = std::max(1e-6, motion.skeleton.rest_height());
  std::vector<Eigen::Vector3d> pos;
  std::vector<Eigen::Quaterniond> rot;
  for (int i = 0; i < n; ++i) {
    const int f = std::clamp(static_cast<int>(std::lround(times[static_cast<size_t>(i)] / motion.frame_time)), 0, motion.frames - 1);
    forward_kinematics(motion.skeleton, motion.pose(f), pos, rot);
    // Centre on the root's floor position; the floor is the lowest joint.
    double floor_y = pos[0].y();
    for (const auto& p : pos) floor_y = std::min(floor_y, p.y());
    const double scale = cell * 0.42 / size;
    auto px = [&](const Eigen::Vector3d& p) { return cell * i + cell / 2.0 + (p.x() - pos[0].x()) * scale; };
    auto py = [&](const Eigen::Vector3d& p) { return cell - 20.0 - (p.y() - floor_y) * scale; };
    c.line(cell * i + 20, cell - 20, cell * (i + 1) - 20, cell - 20, {180, 180, 170}, 2);
    for (size_t j = 1; j < pos.size(); ++j) {
      const auto par = static_cast<size_t>(motion.skeleton.joints[j].parent);
      c.line(px(pos[par]), py(pos[par]), px(pos[j]), py(pos[j]), {40, 60, 140}, 4);
    }
    for (size_t j = 0; j < pos.size(); ++j)
      if (motion.skeleton.joints[j].has_end_site) {
        const Eigen::Vector3d e = pos[j] + rot[j] * motion.skeleton.joints[j].end_site;
        c.line(px(pos[j]), py(pos[j]), px(e), py(e), {40, 60, 140}, 4);
      }
    char label[32];
    std::snprintf(label, sizeof label, "t = %.2f s", times[static_cast<size_t>(i)]);
    c.text(cell * i + 10, cell + 4, label, {0, 0, 0});
  }
  c.save_png(png_path);
}

}  // namespace d2m
