#include "bvh_reader.hpp"

#include <zlib.h>

#include <algorithm>
#include <filesystem>

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <vector>

#include "rt/core/error.hpp"

namespace d2m {
namespace {

// Splits the text into whitespace-separated tokens while tracking line numbers.
class Tokenizer {
 public:
  Tokenizer(std::string_view text, const std::string& name) : text_(text), name_(name) {}

  // Next token, or empty at end of input.
  std::string_view next() {
    skip_space();
    const size_t start = pos_;
    while (pos_ < text_.size() && !is_space(text_[pos_])) ++pos_;
    token_line_ = line_;
    return text_.substr(start, pos_ - start);
  }
  std::string_view expect(const char* what) {
    auto t = next();
    if (t.empty()) fail(std::string("unexpected end of file, expected ") + what);
    return t;
  }
  // Rest of the current line (trimmed), for "Frame Time:" style headers and joint names with spaces.
  std::string_view rest_of_line() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t')) ++pos_;
    const size_t start = pos_;
    while (pos_ < text_.size() && text_[pos_] != '\n' && text_[pos_] != '\r') ++pos_;
    size_t end = pos_;
    while (end > start && is_space(text_[end - 1])) --end;
    token_line_ = line_;
    return text_.substr(start, end - start);
  }
  // True if no more tokens on the current line.
  bool line_done() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t')) ++pos_;
    return pos_ >= text_.size() || text_[pos_] == '\n' || text_[pos_] == '\r';
  }
  bool at_end() {
    skip_space();
    return pos_ >= text_.size();
  }
  size_t remaining() const { return text_.size() - pos_; }
  int line() const { return token_line_; }
  [[noreturn]] void fail(const std::string& msg) const { fail_at(token_line_, msg); }
  [[noreturn]] void fail_at(int line, const std::string& msg) const {
    throw InputError(name_ + ":" + std::to_string(line) + ": " + msg);
  }
  double number(std::string_view t, const char* what) const {
    double v = 0.0;
    const char* b = t.data();
    const char* e = t.data() + t.size();
    if (b != e && *b == '+') ++b;
    auto r = std::from_chars(b, e, v);
    if (r.ec != std::errc() || r.ptr != e) fail(std::string("expected a number for ") + what + ", got '" + std::string(t) + "'");
    if (!std::isfinite(v)) fail(std::string("non-finite value for ") + what + " ('" + std::string(t) + "')");
    return v;
  }

 private:
  static bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v'; }
  void skip_space() {
    while (pos_ < text_.size() && is_space(text_[pos_])) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
  }
  std::string_view text_;
  const std::string& name_;
  size_t pos_ = 0;
  int line_ = 1;
  int token_line_ = 1;
};

bool parse_channel(std::string_view t, Channel& c) {
  static constexpr std::pair<const char*, Channel> names[] = {
      {"Xposition", Channel::Xposition}, {"Yposition", Channel::Yposition}, {"Zposition", Channel::Zposition},
      {"Xrotation", Channel::Xrotation}, {"Yrotation", Channel::Yrotation}, {"Zrotation", Channel::Zrotation}};
  for (auto& [n, ch] : names)
    if (t == n) return c = ch, true;
  return false;
}

class Parser {
 public:
  Parser(std::string_view text, const std::string& name, const BvhLimits& limits)
      : tok_(text, name), limits_(limits) {}

  MotionClip parse() {
    MotionClip clip;
    if (tok_.expect("HIERARCHY") != "HIERARCHY") tok_.fail("expected HIERARCHY at the start of the file");
    auto root = tok_.expect("ROOT");
    if (root != "ROOT") tok_.fail("expected ROOT, got '" + std::string(root) + "'");
    joints(clip.skeleton);
    clip.skeleton.index_channels();
    auto m = tok_.expect("MOTION");
    if (m == "ROOT") tok_.fail("more than one ROOT: only one skeleton per file is supported");
    if (m != "MOTION") tok_.fail("unknown keyword '" + std::string(m) + "' after the hierarchy, expected MOTION");
    motion(clip);
    return clip;
  }

 private:
  Eigen::Vector3d offset() {
    if (tok_.expect("OFFSET") != "OFFSET") tok_.fail("expected OFFSET");
    Eigen::Vector3d o;
    for (int i = 0; i < 3; ++i) o[i] = tok_.number(tok_.expect("an OFFSET value"), "OFFSET");
    return o;
  }

  // The hierarchy is read with an explicit stack of open joints rather than by recursion: a file that
  // nests thousands of joints must meet the joint limit with a clear error, not exhaust the call stack.
  void joints(Skeleton& s) {
    std::vector<int> open;
    begin_joint(s, -1);
    open.push_back(0);
    while (!open.empty()) {
      const int index = open.back();
      auto t = tok_.expect("JOINT, End Site or '}'");
      if (t == "}") {
        open.pop_back();
      } else if (t == "JOINT") {
        open.push_back(begin_joint(s, index));
      } else if (t == "End") {
        if (tok_.expect("Site") != "Site") tok_.fail("expected 'End Site'");
        if (s.joints[index].has_end_site) tok_.fail("joint " + s.joints[index].name + " has two End Sites");
        if (tok_.expect("{") != "{") tok_.fail("expected '{' after End Site");
        s.joints[index].end_site = offset();
        s.joints[index].has_end_site = true;
        if (tok_.expect("}") != "}") tok_.fail("expected '}' to close End Site");
      } else {
        tok_.fail("unknown keyword '" + std::string(t) + "' in joint " + s.joints[index].name);
      }
    }
  }

  // A joint's name, offset and channels; what it holds is read by joints().
  int begin_joint(Skeleton& s, int parent) {
    if (static_cast<int>(s.joints.size()) >= limits_.max_joints)
      tok_.fail("more than " + std::to_string(limits_.max_joints) + " joints: not a skeleton this reader accepts");
    auto name = tok_.rest_of_line();
    if (name.empty()) tok_.fail("joint without a name");
    const int index = static_cast<int>(s.joints.size());
    s.joints.push_back(Joint{});
    s.joints.back().name = std::string(name);
    s.joints.back().parent = parent;
    if (tok_.expect("{") != "{") tok_.fail("expected '{' after joint " + std::string(name));
    s.joints[index].offset = offset();
    if (tok_.expect("CHANNELS") != "CHANNELS") tok_.fail("expected CHANNELS in joint " + std::string(name));
    const double nc = tok_.number(tok_.expect("a channel count"), "CHANNELS");
    if (nc != std::floor(nc) || nc < 0 || nc > 6) tok_.fail("channel count must be 0 to 6, got " + std::to_string(nc));
    for (int i = 0; i < static_cast<int>(nc); ++i) {
      Channel c;
      auto t = tok_.expect("a channel name");
      if (!parse_channel(t, c)) tok_.fail("unknown channel '" + std::string(t) + "'");
      s.joints[index].channels.push_back(c);
    }
    return index;
  }

  void motion(MotionClip& clip) {
    if (tok_.expect("Frames:") != "Frames:") tok_.fail("expected 'Frames:'");
    const double frames = tok_.number(tok_.expect("the frame count"), "Frames");
    if (frames != std::floor(frames) || frames < 1) tok_.fail("Frames must be a positive whole number");
    auto ft = tok_.expect("'Frame Time:'");
    if (ft != "Frame" || tok_.expect("Time:") != "Time:") tok_.fail("expected 'Frame Time:'");
    clip.frame_time = tok_.number(tok_.expect("the frame time"), "Frame Time");
    if (clip.frame_time <= 0.0) tok_.fail("Frame Time must be positive");
    if (clip.frame_time > 10.0) tok_.fail("Frame Time of more than 10 s per frame is not motion capture");
    // Capture runs at up to a few thousand frames per second; far finer frame times are a broken header
    // (1e-11 once overflowed the size of a smoothing kernel).
    if (clip.frame_time < 1e-4) tok_.fail("Frame Time of less than 0.0001 s (over 10,000 frames per second) is not motion capture");
    const long long nc = clip.skeleton.channel_count;
    if (nc == 0) tok_.fail("the skeleton has no channels");
    if (frames * static_cast<double>(nc) > static_cast<double>(limits_.max_values))
      tok_.fail("Frames x channels exceeds the reader's limit of " + std::to_string(limits_.max_values) + " values");
    // Every value takes at least a byte: a header that promises more values than the rest of the file can
    // hold is refused before anything is allocated for them.
    if (frames * static_cast<double>(nc) > static_cast<double>(tok_.remaining()) + 1)
      tok_.fail("Frames: " + std::to_string(static_cast<long long>(frames)) + " x " + std::to_string(nc) + " channels needs at least " +
                std::to_string(static_cast<long long>(frames) * nc) + " bytes of values; the file has " + std::to_string(tok_.remaining()) +
                " left");
    clip.frames = static_cast<int>(frames);
    clip.values.resize(static_cast<size_t>(clip.frames) * static_cast<size_t>(nc));
    double* out = clip.values.data();
    for (int f = 0; f < clip.frames; ++f) {
      for (long long c = 0; c < nc; ++c) {
        auto t = tok_.next();
        if (t.empty())
          tok_.fail_at(c ? frame_line_ : tok_.line(), "truncated MOTION: frame " + std::to_string(f + 1) + " of " + std::to_string(clip.frames) + " has " +
                    std::to_string(c) + " of " + std::to_string(nc) + " values");
        const int line = tok_.line();
        if (c == 0) frame_line_ = line;
        if (line != frame_line_)
          tok_.fail_at(frame_line_, "frame " + std::to_string(f + 1) + " has " + std::to_string(c) + " values, the skeleton has " +
                    std::to_string(nc) + " channels");
        *out++ = tok_.number(t, "a channel value");
      }
      if (!tok_.line_done()) {
        tok_.next();
        tok_.fail("frame " + std::to_string(f + 1) + " has more values than the skeleton's " + std::to_string(nc) +
                  " channels");
      }
    }
    if (!tok_.at_end()) {
      tok_.next();
      tok_.fail("more frames than the header's Frames: " + std::to_string(clip.frames));
    }
  }

  Tokenizer tok_;
  const BvhLimits& limits_;
  int frame_line_ = 0;
};


}  // namespace

namespace {

// d2m reads position channels as the joint's whole local position (they replace its OFFSET; the CMU
// and Bandai files repeat the offset in them). Some exporters (Character Creator's) write them as a
// displacement added to the OFFSET instead, and read the other way their dancer sinks by the offset.
// Which one a file means shows in its numbers: channels that sit nearer zero than the offset are
// displacements, and are turned into positions here.
void normalise_position_channels(MotionClip& clip) {
  const Skeleton& s = clip.skeleton;
  if (clip.frames <= 0) return;
  for (const Joint& j : s.joints) {
    if (j.offset.isZero()) continue;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero(), offset = Eigen::Vector3d::Zero();
    std::vector<std::pair<int, int>> pos;  // (channel index in frame, axis)
    for (size_t c = 0; c < j.channels.size(); ++c)
      if (!is_rotation(j.channels[c])) pos.emplace_back(j.first_channel + static_cast<int>(c), channel_axis(j.channels[c]));
    if (pos.empty()) continue;
    for (int f = 0; f < clip.frames; ++f)
      for (auto [c, axis] : pos) mean[axis] += clip.frame(f)[c] / clip.frames;
    for (auto [c, axis] : pos) offset[axis] = j.offset[axis];
    if ((mean - offset).norm() <= mean.norm()) continue;
    for (int f = 0; f < clip.frames; ++f)
      for (auto [c, axis] : pos) clip.frame(f)[c] += j.offset[axis];
  }
}

}  // namespace

MotionClip read_bvh(std::string_view text, const std::string& source_name, const BvhLimits& limits) {
  MotionClip clip = Parser(text, source_name, limits).parse();
  clip.name = bvh_clip_name(source_name);
  normalise_position_channels(clip);
  return clip;
}

namespace {
// A gzip-compressed BVH (the embedded library's form), inflated up to a bound so that a small file
// cannot claim gigabytes.
std::string read_gzip(const std::string& path, size_t max_bytes) {
  gzFile f = gzopen(path.c_str(), "rb");
  if (!f) throw InputError(path + ": cannot open");
  std::string text;
  char buf[1 << 16];
  for (;;) {
    const int n = gzread(f, buf, sizeof buf);
    if (n < 0) {
      int err = 0;
      const std::string why = gzerror(f, &err);
      gzclose(f);
      throw InputError(path + ": not a valid gzip file (" + why + ")");
    }
    if (n == 0) break;
    text.append(buf, static_cast<size_t>(n));
    if (text.size() > max_bytes) {
      gzclose(f);
      throw InputError(path + ": inflates to more than " + std::to_string(max_bytes >> 20) + " MiB");
    }
  }
  gzclose(f);
  return text;
}
}  // namespace

bool is_bvh_path(const std::string& path) {
  std::string p = path;
  std::transform(p.begin(), p.end(), p.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return p.ends_with(".bvh") || p.ends_with(".bvh.gz");
}

std::string bvh_clip_name(const std::string& path) {
  std::string b = std::filesystem::path(path).filename().string();
  if (b.ends_with(".gz")) b.resize(b.size() - 3);
  const auto dot = b.rfind('.');
  return dot == std::string::npos ? b : b.substr(0, dot);
}

namespace {

// The file into memory once (no second copy), a megabyte at a time; while the hierarchy is being read,
// its joints are counted, so that a file declaring more joints than the reader accepts is refused after
// reading them, not after reading (and holding) all of a huge file.
std::string read_plain(const std::string& path, const BvhLimits& limits) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw InputError(path + ": cannot open");
  const std::streamoff size = in.tellg();
  if (size < 0) throw InputError(path + ": cannot read");
  in.seekg(0);
  const auto total = static_cast<size_t>(size);
  std::string text;
  text.reserve(total);  // reserved, not written: memory is touched only as the file is read
  std::vector<char> chunk(size_t{1} << 20);
  size_t scanned = 0;
  long line = 1, joints = 0;
  bool in_hierarchy = true;
  while (text.size() < total) {
    const size_t n = std::min(total - text.size(), chunk.size());
    if (!in.read(chunk.data(), static_cast<std::streamsize>(n))) throw InputError(path + ": cannot read (the file shrank?)");
    text.append(chunk.data(), n);
    const size_t have = text.size();
    // Whole lines only: a keyword is never split between two reads.
    const size_t last_nl = text.rfind('\n', have - 1);
    const size_t upto = have == total || last_nl == std::string::npos ? (have == total ? have : scanned) : last_nl + 1;
    for (size_t at = scanned; in_hierarchy && at < upto;) {
      const size_t end = std::min(upto, text.find('\n', at) == std::string::npos ? upto : text.find('\n', at) + 1);
      const std::string_view l = std::string_view(text).substr(at, end - at);
      const size_t first = l.find_first_not_of(" \t\r");
      if (first != std::string_view::npos) {
        const std::string_view word = l.substr(first, l.find_first_of(" \t\r\n", first) - first);
        if (word == "MOTION") in_hierarchy = false;
        else if ((word == "JOINT" || word == "ROOT") && ++joints > limits.max_joints)
          throw InputError(path + ":" + std::to_string(line) + ": more than " + std::to_string(limits.max_joints) +
                           " joints: not a skeleton this reader accepts");
      }
      ++line;
      at = end;
    }
    scanned = upto;
  }
  return text;
}

}  // namespace

MotionClip read_bvh_file(const std::string& path, const BvhLimits& limits) {
  std::string text;
  if (path.ends_with(".gz")) {
    text = read_gzip(path, size_t{1} << 30);
  } else {
    text = read_plain(path, limits);
  }
  return read_bvh(text, path, limits);
}

}  // namespace d2m
