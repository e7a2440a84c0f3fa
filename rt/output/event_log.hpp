#pragma once
// The --events log: one JSON object per line, written to a temporary file as the engine runs (by a
// DiskWriter's thread: a slow disk never holds the engine up) and renamed into place when it stops, so a
// crash or a kill leaves no half-written log under the final name.
#include <cstdio>
#include <memory>
#include <string>

#include "disk_writer.hpp"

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
  void line(const std::string& json);  // without the newline; dropped (and counted) if the disk is far behind
  void finish();
  std::uint64_t dropped() const { return writer_ ? writer_->dropped() : 0; }

 private:
  std::string path_, tmp_;
  std::FILE* f_ = nullptr;
  std::unique_ptr<DiskWriter> writer_;
};

}  // namespace d2m
