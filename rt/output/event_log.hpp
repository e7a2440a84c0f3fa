#pragma once
// The --events log: one JSON object per line, written to a temporary file as the engine runs and renamed
// into place when it stops, so a crash or a kill leaves no half-written log under the final name.
#include <cstdio>
#include <string>

namespace d2m {

// `text` as a JSON string literal, quotes included: quotes, backslashes and control characters escaped
// (a clip's name can hold any of them).
std::string json_string(const std::string& text);

class EventLog {
 public:
  explicit EventLog(const std::string& path);  // throws InputError if it cannot be created
  ~EventLog();
  EventLog(const EventLog&) = delete;
  EventLog& operator=(const EventLog&) = delete;
  void line(const std::string& json);  // without the newline
  void finish();

 private:
  std::string path_, tmp_;
  std::FILE* f_ = nullptr;
};

}  // namespace d2m
