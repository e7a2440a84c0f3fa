#include "bvh_writer.hpp"

#include <charconv>
#include <ostream>
#include <sstream>

#include "rt/core/atomic_file.hpp"

namespace d2m {
namespace {

void put_number(std::string& line, double v) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, 6);
  line.append(buf, r.ptr);
}

void put_offset(std::ostream& out, const std::string& indent, const Eigen::Vector3d& o) {
  std::string line = indent + "OFFSET";
  for (int i = 0; i < 3; ++i) line += ' ', put_number(line, o[i]);
  out << line << '\n';
}

}  // namespace

void write_bvh(std::ostream& out, const MotionClip& clip) {
  const auto& joints = clip.skeleton.joints;
  out << "HIERARCHY\n";
  // Depth-first order means a joint's block closes when the next joint is not its descendant.
  std::vector<int> open;  // stack of joint indices whose braces are open
  auto close_to = [&](int parent) {
    while (!open.empty() && open.back() != parent) {
      open.pop_back();
      out << std::string(open.size(), '\t') << "}\n";
    }
  };
  for (size_t i = 0; i < joints.size(); ++i) {
    const Joint& j = joints[i];
    close_to(j.parent);
    const std::string ind(open.size(), '\t');
    out << ind << (j.parent < 0 ? "ROOT " : "JOINT ") << j.name << '\n' << ind << "{\n";
    put_offset(out, ind + '\t', j.offset);
    out << ind << "\tCHANNELS " << j.channels.size();
    for (auto c : j.channels) out << ' ' << channel_name(c);
    out << '\n';
    if (j.has_end_site) {
      out << ind << "\tEnd Site\n" << ind << "\t{\n";
      put_offset(out, ind + "\t\t", j.end_site);
      out << ind << "\t}\n";
    }
    open.push_back(static_cast<int>(i));
  }
  close_to(-1);
  out << "MOTION\nFrames: " << clip.frames << "\nFrame Time: ";
  std::string ft;
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, clip.frame_time);  // shortest form that reads back exactly
  ft.append(buf, r.ptr);
  out << ft << '\n';
  std::string line;
  const int nc = clip.skeleton.channel_count;
  for (int f = 0; f < clip.frames; ++f) {
    line.clear();
    const double* v = clip.frame(f);
    for (int c = 0; c < nc; ++c) {
      if (c) line += ' ';
      put_number(line, v[c]);
    }
    line += '\n';
    out << line;
  }
}

void write_bvh_file(const std::string& path, const MotionClip& clip) {
  write_file_atomically(path, [&](std::ostream& o) { write_bvh(o, clip); });
}

std::string bvh_string(const MotionClip& clip) {
  std::ostringstream s;
  write_bvh(s, clip);
  return s.str();
}

}  // namespace d2m
