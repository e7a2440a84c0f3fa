#include "motion_library.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <filesystem>

#include <zlib.h>

#include "bvh_reader.hpp"
#include "manifest.hpp"
#include "procedural_dancer.hpp"
#include "rt/motion/bvh_writer.hpp"
#include "rt/core/error.hpp"

namespace d2m {
namespace fs = std::filesystem;

namespace {

bool is_bvh(const fs::path& p) { return is_bvh_path(p.string()); }

}  // namespace

std::vector<ClipInput> load_clips(const LibrarySources& src) {
  std::vector<std::string> files;
  std::vector<std::string> manifests;
  for (const auto& p : src.paths) {
    std::error_code ec;
    if (fs::is_directory(p, ec)) {
      for (const auto& e : fs::recursive_directory_iterator(p, ec))
        if (e.is_regular_file() && is_bvh(e.path())) files.push_back(e.path().string());
      if (fs::exists(fs::path(p) / "d2m-manifest.json")) manifests.push_back((fs::path(p) / "d2m-manifest.json").string());
    } else if (fs::is_regular_file(p, ec)) {
      files.push_back(p);
      const auto m = fs::path(p).parent_path() / "d2m-manifest.json";
      if (fs::exists(m)) manifests.push_back(m.string());
    } else {
      throw InputError(p + ": no such file or folder");
    }
  }
  std::sort(files.begin(), files.end());
  files.erase(std::unique(files.begin(), files.end()), files.end());
  if (files.empty()) throw InputError("no .bvh files found in the given paths");
  Manifest manifest;
  if (src.manifest) manifest = read_manifest(*src.manifest);
  else
    for (const auto& m : manifests) {
      auto more = read_manifest(m);
      manifest.rules.insert(manifest.rules.end(), more.rules.begin(), more.rules.end());
    }
  std::vector<ClipInput> out;
  for (const auto& f : files) {
    const std::string name = bvh_clip_name(f);
    const ClipSettings s = manifest.settings_for(name);
    if (s.exclude) continue;
    ClipInput in{read_bvh_file(f), s.style};
    if (src.fps) in.clip.frame_time = 1.0 / *src.fps;  // the command line wins over the manifest
    else if (s.fps) in.clip.frame_time = 1.0 / *s.fps;
    out.push_back(std::move(in));
  }
  if (out.empty()) throw InputError("every clip was excluded by the manifest");
  return out;
}

std::vector<ClipInput> builtin_clips() {
  std::vector<ClipInput> out;
  for (auto& g : builtin_dance_clips()) {
    const std::string text = bvh_string(g.clip);
    out.push_back({read_bvh(text, g.clip.name + ".bvh"), "builtin"});
  }
  return out;
}

MotionDatabase builtin_motion_db() { return build_motion_db(builtin_clips()); }

std::optional<std::string> default_library_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  for (const fs::path& dir : {exe.parent_path() / "data" / "motions" / "cmu-salsa", fs::path(D2M_DEFAULT_MOTIONS_DIR)})
    if (!dir.empty() && fs::is_regular_file(dir / "d2m-manifest.json", ec)) return dir.string();
  return std::nullopt;
}

namespace {

// The default library's database, built once per d2m binary and library content and kept in the user's
// cache: analysing its 8 minutes of capture takes a second (a minute in a sanitizer build), loading
// the database a few milliseconds. A stale or damaged cache entry is rebuilt.
std::string cache_path_for(const std::string& dir) {
  std::error_code ec;
  const char* xdg = std::getenv("XDG_CACHE_HOME");
  const char* home = std::getenv("HOME");
  if (!(xdg && *xdg) && !(home && *home)) return {};
  const fs::path cache = (xdg && *xdg) ? fs::path(xdg) / "d2m" : fs::path(home) / ".cache" / "d2m";
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.is_regular_file()) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  uLong crc = crc32(0L, Z_NULL, 0);
  for (const auto& f : files) {
    const std::string name = f.filename().string();
    crc = crc32(crc, reinterpret_cast<const Bytef*>(name.data()), static_cast<uInt>(name.size()));
    std::ifstream in(f, std::ios::binary);
    char buf[1 << 16];
    while (in.read(buf, sizeof buf) || in.gcount() > 0) crc = crc32(crc, reinterpret_cast<const Bytef*>(buf), static_cast<uInt>(in.gcount()));
  }
  // The binary's identity: a rebuilt d2m may analyse differently.
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  const auto exe_size = fs::file_size(exe, ec);
  const auto exe_time = fs::last_write_time(exe, ec).time_since_epoch().count();
  const std::string id = std::to_string(crc) + "-" + std::to_string(exe_size) + "-" + std::to_string(exe_time);
  return (cache / ("default-library-" + id + ".d2mdb")).string();
}

MotionDatabase open_default_library(const std::string& dir) {
  const std::string cached = cache_path_for(dir);
  std::error_code ec;
  if (!cached.empty() && fs::is_regular_file(cached, ec)) {
    try {
      return load_motion_db(cached);
    } catch (const InputError&) {
      fs::remove(cached, ec);  // damaged: rebuilt below
    }
  }
  MotionDatabase db = open_motion_library(dir);
  if (!cached.empty()) {
    try {
      fs::create_directories(fs::path(cached).parent_path(), ec);
      for (const auto& e : fs::directory_iterator(fs::path(cached).parent_path(), ec))  // older builds' entries
        if (e.path().filename().string().starts_with("default-library-")) fs::remove(e.path(), ec);
      save_motion_db(cached, db);
    } catch (const InputError&) {
      // A read-only cache only costs time.
    }
  }
  return db;
}

}  // namespace

MotionDatabase open_motion_library(const std::string& spec, std::optional<double> fps) {
  if (spec == "builtin") return builtin_motion_db();
  if (spec.empty() || spec == "default") {
    if (const auto dir = default_library_dir()) return open_default_library(*dir);
    std::fprintf(stderr, "d2m: the default motion library (data/motions/cmu-salsa) is missing: dancing the built-in dancer\n");
    return builtin_motion_db();
  }
  if (fs::is_regular_file(spec) && fs::path(spec).extension() == ".d2mdb") return load_motion_db(spec);
  LibrarySources src;
  src.paths = {spec};
  src.fps = fps;
  return build_motion_db(load_clips(src));
}

}  // namespace d2m
