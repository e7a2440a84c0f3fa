#pragma once
// A private X server for the viewer tests: Xvfb on a free display number, DISPLAY set while it runs.
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

#include "process.hpp"

namespace d2m::test {

class Xvfb {
 public:
  explicit Xvfb(const std::filesystem::path& dir) {
    for (int n = 90 + ::getpid() % 200; n < 400 && !proc_; ++n) {
      if (std::filesystem::exists("/tmp/.X11-unix/X" + std::to_string(n)) || std::filesystem::exists("/tmp/.X" + std::to_string(n) + "-lock"))
        continue;
      display_ = ":";
      display_ += std::to_string(n);  // not ":" + ...: GCC 12 -O3 reports a false -Wrestrict there
      auto p = std::make_unique<Process>("Xvfb " + display_ + " -screen 0 1280x720x24 -nolisten tcp", (dir / "xvfb.log").string());
      for (int i = 0; i < 50 && p->running(); ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        if (std::filesystem::exists("/tmp/.X11-unix/X" + std::to_string(n))) {
          proc_ = std::move(p);
          break;
        }
      }
    }
    if (proc_) ::setenv("DISPLAY", display_.c_str(), 1);
  }
  ~Xvfb() {
    if (proc_) proc_->signal(SIGTERM), proc_->wait(5);
    ::unsetenv("DISPLAY");
  }
  bool ok() const { return proc_ != nullptr; }
  const std::string& display() const { return display_; }

 private:
  std::string display_;
  std::unique_ptr<Process> proc_;
};

}  // namespace d2m::test
