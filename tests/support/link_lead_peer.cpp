// A Link peer that leads the session, for the tests of d2m following Link: it plays (start/stop sync on)
// at each tempo of its script for the time given, then leaves the session. Every 5 ms it writes what the
// session says beside JACK's frame clock, so that a test can read the session's beat grid at the JACK
// frames of d2m's beat events. A leader: whenever the session's tempo is not its own (on joining a
// session that was there first, it takes that one's), it sets its own again.
// Usage: link_lead_peer OUT.txt SECONDS BPM [SECONDS BPM ...]
// Lines: jack_frame link_us beat(quantum 4) tempo peers
#include <jack/jack.h>

#include <ableton/Link.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <thread>
#include <vector>

int main(int argc, char** argv) {
  if (argc < 4 || argc % 2) return 2;
  std::vector<std::pair<double, double>> steps;
  for (int i = 2; i + 1 < argc; i += 2) steps.push_back({std::atof(argv[i]), std::atof(argv[i + 1])});
  jack_status_t st{};
  jack_client_t* jack = jack_client_open("link-lead-peer", JackNoStartServer, &st);
  if (!jack || jack_activate(jack) != 0) return 3;
  ableton::Link link(steps[0].second);
  link.enableStartStopSync(true);
  link.enable(true);
  std::FILE* out = std::fopen(argv[1], "w");
  if (!out) return 4;
  {
    auto s = link.captureAppSessionState();
    s.setIsPlaying(true, link.clock().micros());
    link.commitAppSessionState(s);
  }
  for (const auto& [seconds, bpm] : steps) {
    {
      auto s = link.captureAppSessionState();
      s.setTempo(bpm, link.clock().micros());
      s.setIsPlaying(true, link.clock().micros());
      link.commitAppSessionState(s);
    }
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
      const auto now = link.clock().micros();
      const jack_nframes_t frame = jack_frame_time(jack);
      auto s = link.captureAppSessionState();
      // A leader: on joining a session that was there first it takes that session's tempo, and sets its own again.
      if (std::abs(s.tempo() - bpm) > 1e-3 || !s.isPlaying()) {
        s.setTempo(bpm, now);
        s.setIsPlaying(true, now);
        link.commitAppSessionState(s);
      }
      std::fprintf(out, "%u %lld %.6f %.4f %zu\n", frame, static_cast<long long>(now.count()), s.beatAtTime(now, 4.0), s.tempo(), link.numPeers());
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  std::fclose(out);
  link.enable(false);  // leaves the session
  jack_client_close(jack);
  return 0;
}
