#pragma once
// Live sections by energy: the live side cannot see a song's repeats ahead of time (that is the offline
// structure analysis), but it can tell when the music moves to a clearly louder or quieter passage. A new
// section starts when the 2-second mean intensity stays more than `jump_db` away from the current
// section's mean for `hold_s`; sections are labelled A, B, C ... in order of appearance, and a passage
// whose level matches an earlier section's (within jump_db / 2) takes that section's label again.
#include <vector>

namespace d2m {

class EnergySections {
 public:
  explicit EnergySections(double jump_db = 6.0, double hold_s = 2.0) : jump_(jump_db), hold_(hold_s) {}
  // Feeds an intensity value at time t; returns true when a new section starts (label() has it).
  bool push(double t, double db);
  char label() const { return label_; }

 private:
  double jump_, hold_;
  double short_ = 0, section_mean_ = 0;
  int section_n_ = 0;
  bool started_ = false;
  double away_since_ = -1, last_t_ = 0;
  char label_ = 'A';
  std::vector<std::pair<char, double>> seen_;  // label, level
};

}  // namespace d2m
