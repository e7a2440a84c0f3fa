#pragma once
// One Ableton Link peer for the whole process, shared by the Link output (d2m leads the session) and the
// Link beat source (d2m follows it): two peers of one d2m would count each other as the session's other
// peer, and the one that leads would fight the one that follows. While d2m follows, the output publishes
// nothing (`following`).
#include <ableton/Link.hpp>
#include <atomic>

namespace d2m {

struct LinkSession {
  ableton::Link link{120.0};
  std::atomic<bool> following{false};
};

}  // namespace d2m
