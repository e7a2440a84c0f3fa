#include "manifest.hpp"

#include <fnmatch.h>

#include <fstream>
#include <sstream>
#include <nlohmann/json.hpp>

#include "rt/core/error.hpp"

namespace d2m {

ClipSettings Manifest::settings_for(const std::string& clip_name) const {
  ClipSettings s;
  for (const auto& r : rules) {
    if (fnmatch(r.pattern.c_str(), clip_name.c_str(), 0) != 0) continue;
    if (r.settings.fps) s.fps = r.settings.fps;
    if (!r.settings.style.empty()) s.style = r.settings.style;
    if (r.sets_exclude) s.exclude = r.settings.exclude;
  }
  return s;
}

Manifest read_manifest(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open manifest");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_manifest(text.str(), path);
}

Manifest parse_manifest(std::string_view text, const std::string& path) {
  nlohmann::ordered_json j;
  try {
    j = nlohmann::ordered_json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": not valid JSON: " + e.what());
  }
  Manifest m;
  if (!j.is_object() || !j.contains("clips") || !j["clips"].is_object())
    throw InputError(path + ": a manifest is an object with a \"clips\" object");
  for (const auto& [pattern, v] : j["clips"].items()) {
    if (!v.is_object()) throw InputError(path + ": entry \"" + pattern + "\" is not an object");
    Manifest::Rule r{pattern, {}};
    for (const auto& [key, val] : v.items()) {
      if (key == "fps") {
        if (!val.is_number() || val.get<double>() <= 0 || val.get<double>() > 10000)
          throw InputError(path + ": \"" + pattern + "\".fps must be a positive number");
        r.settings.fps = val.get<double>();
      } else if (key == "style") {
        if (!val.is_string()) throw InputError(path + ": \"" + pattern + "\".style must be a string");
        r.settings.style = val.get<std::string>();
      } else if (key == "exclude") {
        if (!val.is_boolean()) throw InputError(path + ": \"" + pattern + "\".exclude must be true or false");
        r.settings.exclude = val.get<bool>();
        r.sets_exclude = true;
      } else if (key != "note") {
        throw InputError(path + ": unknown key \"" + key + "\" in \"" + pattern + "\" (fps, style, exclude, note)");
      }
    }
    m.rules.push_back(std::move(r));
  }
  return m;
}

}  // namespace d2m
