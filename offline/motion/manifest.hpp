#pragma once
// A manifest beside the clips says what their headers get wrong or leave out: the true frame rate,
// a style tag, and which takes to leave out. JSON:
//   {"clips": {"60_*": {"fps": 60, "style": "salsa"}, "60_06_scaled": {"exclude": true}}}
// Keys are shell globs on the clip's file name without extension; later keys override earlier ones.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace d2m {

struct ClipSettings {
  std::optional<double> fps;
  std::string style;
  bool exclude = false;
};

struct Manifest {
  struct Rule {
    std::string pattern;
    ClipSettings settings;
    bool sets_exclude = false;  // whether the rule says "exclude" at all: a rule that does not leaves it as it was
  };
  std::vector<Rule> rules;

  ClipSettings settings_for(const std::string& clip_name) const;
};

Manifest read_manifest(const std::string& path);
// The same from the manifest's text; `path` names it in errors.
Manifest parse_manifest(std::string_view text, const std::string& path);

}  // namespace d2m
