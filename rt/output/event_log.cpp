#include "event_log.hpp"

#include <unistd.h>

#include "rt/core/error.hpp"

namespace d2m {

std::string json_string(const std::string& text) {
  std::string out = "\"";
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += ch;
    } else if (c < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

EventLog::EventLog(const std::string& path) : path_(path), tmp_(path + "." + std::to_string(::getpid()) + ".tmp") {
  f_ = std::fopen(tmp_.c_str(), "wb");
  if (!f_) throw InputError("cannot write " + path + ": its directory is not writable");
  writer_ = std::make_unique<DiskWriter>(f_);
}

EventLog::~EventLog() {
  if (writer_) writer_->drain();
  if (f_) std::fclose(f_), std::remove(tmp_.c_str());
}

void EventLog::line(const std::string& json) {
  if (!f_) return;
  writer_->write(json + '\n');
}

void EventLog::finish() {
  if (!f_) return;
  writer_->drain();
  const bool ok = !writer_->failed() && std::fflush(f_) == 0 && ::fsync(::fileno(f_)) == 0;
  std::fclose(f_);
  f_ = nullptr;
  if (!ok || std::rename(tmp_.c_str(), path_.c_str()) != 0) {
    std::remove(tmp_.c_str());
    throw InputError("cannot write " + path_);
  }
}

}  // namespace d2m
