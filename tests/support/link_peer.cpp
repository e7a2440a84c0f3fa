// A second, independent Link peer for the tests: joins the session at its own tempo, and every 10 ms
// writes what the session says now beside JACK's frame clock, so that a test can read the session's
// beat grid at the JACK frames of d2m's beat events.
// Usage: link_peer OUT.txt SECONDS. Lines: jack_frame link_us beat(quantum 1) tempo peers
#include <jack/jack.h>

#include <ableton/Link.hpp>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>

int main(int argc, char** argv) {
  if (argc != 3) return 2;
  const double seconds = std::atof(argv[2]);
  jack_status_t st{};
  jack_client_t* jack = jack_client_open("link-peer", JackNoStartServer, &st);
  if (!jack) return 3;
  if (jack_activate(jack) != 0) return 3;
  ableton::Link link(90.0);
  link.enable(true);
  std::FILE* out = std::fopen(argv[1], "w");
  if (!out) return 4;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    const auto now = link.clock().micros();
    const jack_nframes_t frame = jack_frame_time(jack);
    const auto s = link.captureAppSessionState();
    std::fprintf(out, "%u %lld %.6f %.4f %zu\n", frame, static_cast<long long>(now.count()), s.beatAtTime(now, 1.0), s.tempo(),
                 link.numPeers());
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::fclose(out);
  link.enable(false);
  jack_client_close(jack);
  return 0;
}
