#include "motion_db.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>


#include "rt/core/atomic_file.hpp"
#include "rt/core/binary_io.hpp"
#include "rt/core/error.hpp"

namespace d2m {
namespace {

constexpr char kMagic[8] = {'D', '2', 'M', 'M', 'D', 'B', '\r', '\n'};
constexpr size_t kHeaderBytes = 8 + 4 + 4 + 8 + 4 + 4;

std::uint32_t crc32_of(std::string_view s) {
  uLong c = crc32(0L, Z_NULL, 0);
  // zlib takes uInt lengths: feed large payloads in pieces.
  size_t pos = 0;
  while (pos < s.size()) {
    const size_t n = std::min<size_t>(s.size() - pos, 1u << 30);
    c = crc32(c, reinterpret_cast<const Bytef*>(s.data() + pos), static_cast<uInt>(n));
    pos += n;
  }
  return static_cast<std::uint32_t>(c);
}

void put_skeleton(ByteWriter& w, const Skeleton& s) {
  w.put<std::uint32_t>(static_cast<std::uint32_t>(s.joints.size()));
  for (const auto& j : s.joints) {
    w.put_string(j.name);
    w.put<std::int32_t>(j.parent);
    for (int i = 0; i < 3; ++i) w.put<double>(j.offset[i]);
    w.put<std::uint8_t>(static_cast<std::uint8_t>(j.channels.size()));
    for (auto c : j.channels) w.put<std::uint8_t>(static_cast<std::uint8_t>(c));
    w.put<std::uint8_t>(j.has_end_site ? 1 : 0);
    for (int i = 0; i < 3; ++i) w.put<double>(j.end_site[i]);
  }
}

Skeleton get_skeleton(ByteReader& r) {
  Skeleton s;
  const auto n = r.get<std::uint32_t>();
  if (n == 0 || n > 4096) r.fail("implausible joint count " + std::to_string(n));
  s.joints.resize(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    auto& j = s.joints[i];
    j.name = r.get_string(4096);
    j.parent = r.get<std::int32_t>();
    if (j.parent >= static_cast<std::int32_t>(i) || (i > 0 && j.parent < 0) || (i == 0 && j.parent != -1))
      r.fail("joint " + std::to_string(i) + " has an invalid parent");
    for (int k = 0; k < 3; ++k) j.offset[k] = r.get<double>();
    const auto nc = r.get<std::uint8_t>();
    if (nc > 6) r.fail("joint with more than 6 channels");
    for (int k = 0; k < nc; ++k) {
      const auto c = r.get<std::uint8_t>();
      if (c > static_cast<std::uint8_t>(Channel::Zrotation)) r.fail("unknown channel code");
      j.channels.push_back(static_cast<Channel>(c));
    }
    j.has_end_site = r.get<std::uint8_t>() != 0;
    for (int k = 0; k < 3; ++k) j.end_site[k] = r.get<double>();
  }
  s.index_channels();
  return s;
}

template <class V>
void check_size(const ByteReader& r, const V& v, size_t expected, const char* what) {
  if (v.size() != expected) r.fail(std::string(what) + " has the wrong size");
}

// A NaN or an infinity would pass through every pose to the outputs: refused where it is read.
void check_finite(const ByteReader& r, const std::vector<float>& v, const std::string& what) {
  for (float x : v)
    if (!std::isfinite(x)) r.fail(what + " holds a value that is not a finite number");
}

}  // namespace

void MotionDatabase::pose(int clip, int frame, Pose& out) const {
  const DbClip& c = clips[static_cast<size_t>(clip)];
  const size_t nj = skeleton.joints.size();
  if (out.rotation.size() != nj) out.resize(nj);
  const float* q = c.rotations.data() + static_cast<size_t>(frame) * nj * 4;
  for (size_t j = 0; j < nj; ++j) {
    out.rotation[j] = Eigen::Quaterniond(q[4 * j], q[4 * j + 1], q[4 * j + 2], q[4 * j + 3]);
    out.translation[j] = skeleton.joints[j].offset;
  }
  const size_t nt = translating_joints.size();
  const float* t = c.translations.data() + static_cast<size_t>(frame) * nt * 3;
  for (size_t k = 0; k < nt; ++k)
    out.translation[static_cast<size_t>(translating_joints[k])] = Eigen::Vector3d(t[3 * k], t[3 * k + 1], t[3 * k + 2]);
}

void MotionDatabase::pose_at(int clip, double src_s, Pose& out, Pose& scratch) const {
  const DbClip& c = clips[static_cast<size_t>(clip)];
  const double f = std::clamp(src_s * c.fps, 0.0, static_cast<double>(c.frames - 1));
  const int a = static_cast<int>(std::floor(f));
  const int b = std::min(c.frames - 1, a + 1);
  const double u = f - a;
  pose(clip, a, out);
  if (u <= 1e-9 || a == b) return;
  pose(clip, b, scratch);
  for (size_t j = 0; j < out.rotation.size(); ++j) {
    out.rotation[j] = out.rotation[j].slerp(u, scratch.rotation[j]);
    out.translation[j] = (1 - u) * out.translation[j] + u * scratch.translation[j];
  }
}

std::string serialize_motion_db(const MotionDatabase& db) {
  ByteWriter w;
  put_skeleton(w, db.skeleton);
  w.put<double>(db.height);
  w.put_vector(db.translating_joints);
  w.put_vector(db.feature_joints);
  w.put_vector(db.joint_weights);
  w.put(db.thresholds);
  w.put<std::uint32_t>(static_cast<std::uint32_t>(db.clips.size()));
  for (const auto& c : db.clips) {
    w.put_string(c.name);
    w.put_string(c.style);
    w.put<double>(c.fps);
    w.put<std::int32_t>(c.frames);
    w.put_vector(c.rotations);
    w.put_vector(c.translations);
    w.put_vector(c.effort);
    w.put_vector(c.keyframes);
    w.put_vector(c.intensity);
    w.put_vector(c.features);
  }
  w.put_vector(db.transitions);
  const std::string& payload = w.bytes();
  ByteWriter h;
  h.bytes().append(kMagic, sizeof kMagic);
  h.put<std::uint32_t>(kMotionDbVersion);
  h.put<std::uint32_t>(0);
  h.put<std::uint64_t>(payload.size());
  h.put<std::uint32_t>(crc32_of(payload));
  h.put<std::uint32_t>(0);
  return h.bytes() + payload;
}

MotionDatabase deserialize_motion_db(std::string_view bytes, const std::string& what) {
  ByteReader hr(bytes, what);
  if (bytes.size() < kHeaderBytes || std::string_view(bytes.data(), 8) != std::string_view(kMagic, 8))
    hr.fail("not a d2m motion database (bad magic)");
  for (int i = 0; i < 8; ++i) hr.get<char>();
  const auto version = hr.get<std::uint32_t>();
  if (version != kMotionDbVersion)
    hr.fail("format version " + std::to_string(version) + ", this d2m reads version " + std::to_string(kMotionDbVersion) +
            ": rebuild it with `d2m motion-db build`");
  hr.get<std::uint32_t>();
  const auto size = hr.get<std::uint64_t>();
  const auto crc = hr.get<std::uint32_t>();
  hr.get<std::uint32_t>();
  if (size != bytes.size() - kHeaderBytes)
    hr.fail("truncated or padded: header says " + std::to_string(size) + " payload bytes, file has " +
            std::to_string(bytes.size() - kHeaderBytes));
  const std::string_view payload = bytes.substr(kHeaderBytes);
  if (crc32_of(payload) != crc) hr.fail("checksum mismatch: the file is corrupt");

  ByteReader r(payload, what);
  MotionDatabase db;
  db.skeleton = get_skeleton(r);
  const size_t nj = db.skeleton.joints.size();
  db.height = r.get<double>();
  if (!(db.height > 0 && db.height < 1e6)) r.fail("implausible skeleton height");
  db.translating_joints = r.get_vector<std::int32_t>(nj);
  db.feature_joints = r.get_vector<std::int32_t>(nj);
  for (auto j : db.translating_joints)
    if (j < 0 || static_cast<size_t>(j) >= nj) r.fail("translating joint index out of range");
  for (auto j : db.feature_joints)
    if (j < 0 || static_cast<size_t>(j) >= nj) r.fail("feature joint index out of range");
  db.joint_weights = r.get_vector<float>(nj);
  check_size(r, db.joint_weights, nj, "joint weights");
  db.thresholds = r.get<ConnectabilityThresholds>();
  if (!std::isfinite(db.thresholds.max_pose) || !std::isfinite(db.thresholds.max_velocity)) r.fail("connectability thresholds are not finite");
  check_finite(r, db.joint_weights, "joint weights");
  const auto nclips = r.get<std::uint32_t>();
  if (nclips > 100000) r.fail("implausible clip count");
  const std::uint64_t cap = r.remaining();
  db.clips.resize(nclips);
  for (auto& c : db.clips) {
    c.name = r.get_string();
    c.style = r.get_string();
    c.fps = r.get<double>();
    c.frames = r.get<std::int32_t>();
    if (!(c.fps > 0 && c.fps < 10000) || c.frames <= 0) r.fail("clip " + c.name + " has an invalid fps or frame count");
    const auto f = static_cast<size_t>(c.frames);
    c.rotations = r.get_vector<float>(cap);
    check_size(r, c.rotations, f * nj * 4, "rotations");
    c.translations = r.get_vector<float>(cap);
    check_size(r, c.translations, f * db.translating_joints.size() * 3, "translations");
    c.effort = r.get_vector<float>(cap);
    check_size(r, c.effort, f, "effort");
    c.keyframes = r.get_vector<std::int32_t>(f);
    for (size_t k = 0; k < c.keyframes.size(); ++k)
      if (c.keyframes[k] < 0 || c.keyframes[k] >= c.frames || (k && c.keyframes[k] <= c.keyframes[k - 1]))
        r.fail("clip " + c.name + " has keyframes out of order or range");
    c.intensity = r.get_vector<float>(f);
    check_size(r, c.intensity, c.keyframes.empty() ? 0 : c.keyframes.size() - 1, "intensity");
    c.features = r.get_vector<float>(cap);
    check_size(r, c.features, f * db.feature_stride(), "features");
    check_finite(r, c.rotations, "clip " + c.name + ": rotations");
    check_finite(r, c.translations, "clip " + c.name + ": translations");
    check_finite(r, c.effort, "clip " + c.name + ": effort");
    check_finite(r, c.intensity, "clip " + c.name + ": intensity");
    check_finite(r, c.features, "clip " + c.name + ": features");
  }
  db.transitions = r.get_vector<Transition>(cap);
  for (const auto& t : db.transitions)
    if (t.from_clip >= nclips || t.to_clip >= nclips || t.from_key >= db.clips[t.from_clip].keyframes.size() ||
        t.to_key >= db.clips[t.to_clip].keyframes.size())
      r.fail("transition refers to a clip or keyframe that does not exist");
  if (r.remaining() != 0) r.fail("trailing bytes after the transition table");
  return db;
}

void save_motion_db(const std::string& path, const MotionDatabase& db) {
  const std::string bytes = serialize_motion_db(db);
  write_file_atomically(path, [&](std::ostream& o) { o.write(bytes.data(), static_cast<std::streamsize>(bytes.size())); });
}

MotionDatabase load_motion_db(const std::string& path) {
  // The header is read and checked first, then the file is read into memory (not mapped: a file cut
  // short while mapped would raise SIGBUS in the parser instead of an error).
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw InputError(path + ": cannot open");
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) throw InputError(path + ": not a regular file");
  const auto size = static_cast<size_t>(st.st_size);
  if (size == 0) throw InputError(path + ": empty file, not a d2m motion database");
  std::string bytes(std::min(size, kHeaderBytes), '\0');
  auto read_at = [&](size_t from, size_t n) {
    for (size_t done = 0; done < n;) {
      const ssize_t r = ::pread(fd, bytes.data() + from + done, n - done, static_cast<off_t>(from + done));
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0) throw InputError(path + ": cannot read (the file shrank while it was read?)");
      done += static_cast<size_t>(r);
    }
  };
  read_at(0, bytes.size());
  if (bytes.size() < kHeaderBytes || std::string_view(bytes.data(), 8) != std::string_view(kMagic, 8))
    throw InputError(path + ": not a d2m motion database (bad magic)");
  // The payload size the header claims must be what the file holds, before anything that large is read.
  std::uint64_t claimed = 0;
  std::memcpy(&claimed, bytes.data() + 16, sizeof claimed);
  if (claimed != size - kHeaderBytes)
    throw InputError(path + ": truncated or padded: header says " + std::to_string(claimed) + " payload bytes, file has " +
                     std::to_string(size - kHeaderBytes));
  bytes.resize(size);
  read_at(kHeaderBytes, size - kHeaderBytes);
  return deserialize_motion_db(bytes, path);
}

}  // namespace d2m
