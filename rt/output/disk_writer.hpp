#pragma once
// Writes lines to a file from its own thread, fed by a lock-free queue, so that a slow or stalled disk
// never holds up the thread that produces them (the engine's pose clock). A full queue drops the line
// and counts it; nothing blocks the producer.
#include <atomic>
#include <boost/lockfree/spsc_queue.hpp>
#include <cstdint>
#include <cstdio>
#include <string>
#include <thread>

namespace d2m {

class DiskWriter {
 public:
  static constexpr std::size_t kCapacity = 8192;  // lines waiting at most (80 s of 100 Hz poses)
  // Writes to `file` (open for writing), which the caller keeps and closes after drain().
  explicit DiskWriter(std::FILE* file);
  ~DiskWriter();
  DiskWriter(const DiskWriter&) = delete;
  DiskWriter& operator=(const DiskWriter&) = delete;

  // One producer thread: queues the text (a newline is not added); false, and counted, when full.
  bool write(std::string text);
  // Writes everything queued, then stops the thread and flushes; the file stays open (file()).
  void drain();
  std::FILE* file() const { return file_; }
  std::uint64_t written() const { return written_.load(); }  // pieces written
  std::uint64_t dropped() const { return dropped_.load(); }
  bool failed() const { return failed_.load(); }  // a write to the file failed

 private:
  void run();
  std::FILE* file_;
  boost::lockfree::spsc_queue<std::string*, boost::lockfree::capacity<kCapacity>> queue_;
  std::atomic<bool> running_{true}, failed_{false};
  std::atomic<std::uint64_t> written_{0}, dropped_{0};
  std::thread thread_;
};

}  // namespace d2m
