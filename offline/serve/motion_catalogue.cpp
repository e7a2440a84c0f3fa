#include "motion_catalogue.hpp"

#include <filesystem>

#include "offline/motion/motion_library.hpp"

namespace d2m::serve {

namespace {
double library_seconds(const MotionDatabase& db) {
  double s = 0;
  for (const auto& c : db.clips) s += c.frames / c.fps;
  return s;
}
}  // namespace

MotionCatalogue::MotionCatalogue(const std::vector<std::string>& specs, const std::string& db_dir) {
  for (const auto& spec : specs) {
    std::filesystem::path p(spec);
    while (p.has_parent_path() && p.filename().empty()) p = p.parent_path();  // "salsa/" -> "salsa"
    std::string base = p.stem().string();
    if (base.empty()) base = "library";
    std::string name = base;
    for (int k = 2; find(name); ++k) name = base + "-" + std::to_string(k);
    CatalogueEntry e{name, spec, open_motion_library(spec), 0};
    e.seconds = library_seconds(e.db);
    entries_.push_back(std::move(e));
  }
  if (const auto dir = default_library_dir(); dir && !find("cmu-salsa")) {
    CatalogueEntry e{"cmu-salsa", *dir, open_motion_library(*dir), 0};
    e.seconds = library_seconds(e.db);
    entries_.push_back(std::move(e));
  }
  if (!find("builtin")) {
    CatalogueEntry e{"builtin", "built-in", open_motion_library("builtin"), 0};
    e.seconds = library_seconds(e.db);
    entries_.push_back(std::move(e));
  }
  std::filesystem::create_directories(db_dir);
  for (auto& e : entries_) {
    const std::optional<std::string> cached = cached_library_file(e.source == "built-in" ? "builtin" : e.source);
    if (e.source.size() > 6 && e.source.ends_with(".d2mdb")) {
      e.db_file = std::filesystem::absolute(e.source).string();
    } else if (cached) {
      // The user's cache already holds it: a hard link (a copy across file systems) keeps it for the jobs
      // even if the cache lets it go.
      e.db_file = std::filesystem::absolute(std::filesystem::path(db_dir) / (e.name + ".d2mdb")).string();
      std::error_code ec;
      std::filesystem::remove(e.db_file, ec);
      std::filesystem::create_hard_link(*cached, e.db_file, ec);
      if (ec) std::filesystem::copy_file(*cached, e.db_file, std::filesystem::copy_options::overwrite_existing);
    } else {
      e.db_file = std::filesystem::absolute(std::filesystem::path(db_dir) / (e.name + ".d2mdb")).string();
      save_motion_db(e.db_file, e.db);
    }
  }
}

const CatalogueEntry* MotionCatalogue::find(const std::string& name) const {
  for (const auto& e : entries_)
    if (e.name == name) return &e;
  return nullptr;
}

}  // namespace d2m::serve
