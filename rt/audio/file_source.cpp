#include "file_source.hpp"

#include <chrono>
#include <exception>

namespace d2m {

FileSource::FileSource(const std::string& path, double rate, int period, bool freewheel, std::function<void()> between)
    : path_(path), rate_(rate), period_(period), freewheel_(freewheel), between_(std::move(between)),
      reader_(std::make_unique<AudioFileReader>(path, rate)) {}

FileSource::~FileSource() { stop(); }

void FileSource::start(AudioCallback cb) {
  thread_ = std::thread([this, cb = std::move(cb)] {
    std::vector<float> buf(static_cast<size_t>(period_));
    const float* ch = buf.data();
    const auto t0 = std::chrono::steady_clock::now();
    long long n = 0;
    try {
      while (!stop_) {
        const size_t got = reader_->read(buf.data(), buf.size());
        if (got == 0) break;
        std::fill(buf.begin() + static_cast<long>(got), buf.end(), 0.0f);
        cb(&ch, 1, period_, 0);
        ++n;
        if (freewheel_) {
          if (between_) between_();
        } else {
          std::this_thread::sleep_until(t0 + std::chrono::duration<double>(n * period_ / rate_));
        }
      }
    } catch (const std::exception& e) {
      error_ = e.what();
      failed_ = true;
    }
    done_ = true;
  });
}

void FileSource::stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

std::string FileSource::describe() const {
  return path_ + (freewheel_ ? " (freewheel)" : " (real time)") + " at " + std::to_string(static_cast<int>(rate_)) + " Hz";
}

}  // namespace d2m
