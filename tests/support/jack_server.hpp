#pragma once
// A private JACK server (jackd with the dummy driver) for the service tests, and what they ask of it.
#include <jack/jack.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "process.hpp"
#include "test_support.hpp"

namespace d2m::test {

using nlohmann::json;
namespace fs = std::filesystem;

// JACK's clients share a Berkeley DB for port metadata (/dev/shm/jack_db-UID). A client killed while it
// held the database's lock (tests stop servers and clients mid-run) leaves the lock held, and every later
// server and client of this user waits on it for ever. With no JACK server running nothing has the
// database open, so a server about to start removes it and the first client makes it afresh.
inline bool a_jackd_runs() {
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string pid = e.path().filename().string();
    if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream comm(e.path() / "comm");
    std::string name;
    if (std::getline(comm, name) && name == "jackd") return true;
  }
  return false;
}
inline void clear_stale_jack_metadata() {
  if (a_jackd_runs()) return;  // another test's server: the database may be in use
  std::error_code ec;
  fs::remove_all("/dev/shm/jack_db-" + std::to_string(::getuid()), ec);
}

// A private JACK server per test. Each test has its own fixed name (0 to 8, each used by one test only),
// so tests running side by side do not meet, and a server that died without unregistering leaves a registry entry the next one of that name
// reclaims (JACK keeps at most 8 entries, and a name per process would use them up run after run).
class JackServer {
 public:
  explicit JackServer(const fs::path& dir, int n = 0, int period = 256)
      : name_("d2m-test-" + std::to_string(n)), log_((dir / ("jackd-" + name_ + ".log")).string()), period_(period) {
    ::setenv("JACK_DEFAULT_SERVER", name_.c_str(), 1);
    ::setenv("JACK_NO_AUDIO_RESERVATION", "1", 1);
  }
  bool start() {
    clear_stale_jack_metadata();
    proc_ = std::make_unique<Process>("jackd --no-realtime -n " + name_ + " -d dummy -r 48000 -p " + std::to_string(period_), log_);
    for (int i = 0; i < 100; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      jack_status_t st{};
      if (jack_client_t* c = jack_client_open("probe", JackNoStartServer, &st)) {
        jack_client_close(c);
        // A server of this name that is not ours (another test's, running side by side) answers too,
        // while ours exits: that would put two tests on one server's clock.
        std::this_thread::sleep_for(std::chrono::milliseconds(300));
        return proc_->running();
      }
      if (!proc_->running()) return false;
    }
    return false;
  }
  void stop() {
    if (!proc_) return;
    proc_->signal(SIGTERM);
    if (proc_->wait(5) < 0) proc_->signal(SIGKILL), proc_->wait(5);
    proc_.reset();
  }
  ~JackServer() { stop(); }
  std::string log() const { return read_text(log_); }

 private:
  std::string name_, log_;
  int period_;
  std::unique_ptr<Process> proc_;
};

inline bool wait_for_port(const std::string& port, double timeout_s) {
  jack_status_t st{};
  jack_client_t* c = jack_client_open("probe-port", JackNoStartServer, &st);
  if (!c) return false;
  bool found = false;
  for (int i = 0; i < timeout_s * 20 && !found; ++i) {
    found = jack_port_by_name(c, port.c_str()) != nullptr;
    if (!found) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  jack_client_close(c);
  return found;
}

inline std::vector<json> read_events(const fs::path& p) {
  std::vector<json> out;
  std::istringstream in(read_text(p));
  std::string line;
  while (std::getline(in, line)) out.push_back(json::parse(line));
  return out;
}

}  // namespace d2m::test
