#include "disk_writer.hpp"

#include <chrono>
#include <memory>

namespace d2m {

DiskWriter::DiskWriter(std::FILE* file) : file_(file), thread_([this] { run(); }) {}

DiskWriter::~DiskWriter() {
  drain();
  std::string* s = nullptr;
  while (queue_.pop(s)) delete s;
}

bool DiskWriter::write(std::string text) {
  auto* s = new std::string(std::move(text));
  if (queue_.push(s)) return true;
  delete s;
  dropped_.fetch_add(1, std::memory_order_relaxed);
  return false;
}

void DiskWriter::drain() {
  if (!running_.exchange(false)) return;
  thread_.join();
  if (file_ && std::fflush(file_) != 0) failed_ = true;
}

void DiskWriter::run() {
  std::string* s = nullptr;
  for (;;) {
    const bool more = running_.load(std::memory_order_acquire);
    bool any = false;
    while (queue_.pop(s)) {
      std::unique_ptr<std::string> owned(s);
      any = true;
      if (std::fwrite(owned->data(), 1, owned->size(), file_) != owned->size()) failed_ = true;
      else written_.fetch_add(1, std::memory_order_relaxed);
    }
    if (!more) return;  // everything queued before drain() is written
    if (!any) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

}  // namespace d2m
