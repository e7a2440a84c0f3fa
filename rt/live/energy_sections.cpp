#include "energy_sections.hpp"

#include <cmath>

namespace d2m {

bool EnergySections::push(double t, double db) {
  const double dt = started_ ? t - last_t_ : 0.0;
  last_t_ = t;
  if (!started_) {
    short_ = section_mean_ = db, section_n_ = 1, started_ = true;
    seen_.push_back({label_, db});
    return false;
  }
  short_ += (dt > 0 ? std::min(1.0, dt / 2.0) : 0.0) * (db - short_);
  if (std::abs(short_ - section_mean_) <= jump_) {
    away_since_ = -1;
    section_mean_ += (short_ - section_mean_) / ++section_n_;
    for (auto& s : seen_)
      if (s.first == label_) s.second = section_mean_;
    return false;
  }
  if (away_since_ < 0) away_since_ = t;
  if (t - away_since_ < hold_) return false;
  // A new passage: an earlier section's label if the level matches one, else the next letter.
  char next = 0;
  for (const auto& s : seen_)
    if (std::abs(s.second - short_) < jump_ / 2) next = s.first;
  if (!next) {
    next = static_cast<char>('A' + static_cast<int>(seen_.size()) % 26);
    seen_.push_back({next, short_});
  }
  label_ = next;
  section_mean_ = short_, section_n_ = 1, away_since_ = -1;
  return true;
}

}  // namespace d2m
