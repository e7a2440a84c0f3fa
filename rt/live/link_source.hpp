#pragma once
// The Ableton Link beat source: d2m as a peer that follows the session (DJ software, a DAW). Its own
// thread reads the session every 2 ms and publishes its tempo and beat position, the quantum being the
// bar's beats, so that the session's bar phase is d2m's bar. It never commits anything to the session:
// a follower must not fight the tempo it follows.
//
// Playing: with start/stop sync, the session says whether it plays; a session whose peers never said
// (Link apps without start/stop sync) counts as playing while it has peers, but only the explicit
// `--beat-source link` follows it then (`transport` false): auto waits for a session that says it plays,
// so that a VJ tool following d2m's own Link output is not taken for a lead.
#include <atomic>
#include <memory>
#include <thread>

#include "beat_source.hpp"

namespace d2m {

struct LinkSession;
std::shared_ptr<LinkSession> make_link_session();

class LinkSource : public BeatSource {
 public:
  LinkSource(std::shared_ptr<LinkSession> session, int quantum);
  ~LinkSource() override;
  BeatSourceKind kind() const override { return BeatSourceKind::Link; }
  void start() override;
  void stop() override;
  // The selector says when d2m follows: the Link output then publishes nothing.
  void set_following(bool f);

 private:
  void run();
  std::shared_ptr<LinkSession> session_;
  int quantum_;
  std::thread thread_;
  std::atomic<bool> running_{false};
};

}  // namespace d2m
