#pragma once
// The motion libraries a server offers, loaded once at start-up and kept as .d2mdb files, which a job's
// process maps in milliseconds, so that a job starts dancing at once.
#include <string>
#include <vector>

#include "rt/motion/motion_db.hpp"

namespace d2m::serve {

struct CatalogueEntry {
  std::string name;         // what the page and the API call it
  std::string source;       // the path it came from, or "built-in"
  MotionDatabase db;
  double seconds = 0;
  std::string db_file;      // the library as a .d2mdb, for job processes
};

class MotionCatalogue {
 public:
  // `specs` as for --motions (a .d2mdb, a BVH folder or file), then the shipped CMU salsa library, then
  // the procedural dancer ("builtin"); the first is the default. Names are the file or folder stems.
  // Libraries that are not already a .d2mdb are written as NAME.d2mdb into `db_dir`.
  MotionCatalogue(const std::vector<std::string>& specs, const std::string& db_dir);
  const std::vector<CatalogueEntry>& entries() const { return entries_; }
  const CatalogueEntry* find(const std::string& name) const;  // nullptr if unknown
  const CatalogueEntry& fallback() const { return entries_.front(); }

 private:
  std::vector<CatalogueEntry> entries_;
};

}  // namespace d2m::serve
