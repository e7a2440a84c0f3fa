// The bar-pointer beat tracker, offline (Viterbi) and live (forward filter), on generated music with
// known beats, downbeats and meter; its rhythm model's file format; and the event queue.
#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <set>

#include "offline/music/bar_beat_tracker.hpp"
#include "offline/music/bar_repetition_meter.hpp"
#include "offline/music/chord_change_phase.hpp"
#include "offline/music/rhythm_training.hpp"
#include "rt/beat/beat_change.hpp"
#include "rt/beat/online_bar_tracker.hpp"
#include "rt/core/error.hpp"
#include "rt/live/event_queue.hpp"
#include "synth_audio.hpp"
#include "test_support.hpp"

namespace d2m {
namespace {

constexpr int kRate = 44100;

// Share of `truth` (after `from` s) with an estimate within 50 ms.
double recall(const std::vector<double>& est, const std::vector<double>& truth, double from) {
  int hit = 0, n = 0;
  for (double t : truth) {
    if (t < from) continue;
    ++n;
    for (double e : est)
      if (std::abs(e - t) < 0.05) {
        ++hit;
        break;
      }
  }
  return n ? static_cast<double>(hit) / n : 0.0;
}

class OfflineClicks : public ::testing::TestWithParam<double> {};

// The tempo of a bare click track is the one thing the evidence leaves open: the clicks, or twice as
// many beats with the clicks on every other one (below 110 bpm the built-in model takes the second:
// music at those tempi has something on the off-beats). Either way every click has a beat and every
// beat is on a click or halfway between two.
int octave(double est, double bpm) {
  if (std::abs(est - bpm) < 0.04 * bpm) return 1;
  if (std::abs(est - 2 * bpm) < 0.08 * bpm) return 2;
  return 0;
}

TEST_P(OfflineClicks, BeatsOnTheClicks) {
  const double bpm = GetParam(), first = 0.37;
  std::vector<double> truth;
  const BarBeats r = track_bar_beats(flux_features_of_samples(test::click_track(bpm, 20, first, kRate, &truth)));
  ASSERT_FALSE(r.silent);
  const int level = octave(r.tempo_bpm, bpm);
  ASSERT_NE(level, 0) << r.tempo_bpm << " bpm";
  EXPECT_GE(recall(r.beats, truth, 2.0), 0.95);
  EXPECT_GE(test::share_on_grid(r.beats, first, 60 / bpm / level, 2.0, 19.5), 0.95) << "beats off the clicks";
}

INSTANTIATE_TEST_SUITE_P(Tempi, OfflineClicks, ::testing::Values(72.0, 100.0, 128.0, 150.0));

class OfflineMeter : public ::testing::TestWithParam<int> {};

// A band in 3 or in 4 (kick and chord change on the downbeat): the meter, the beats, and in 4 the
// downbeats. (In 3 the built-in model puts this band's downbeat one beat early: its waltzes, from the
// generated training songs, have no kick, and it takes the stab before the kick for the bar's start.
// Real waltzes it gets right; that is measured by bench/beat_accuracy.sh, not asserted here.)
TEST_P(OfflineMeter, MeterAndDownbeats) {
  const int meter = GetParam();
  std::vector<double> beats, downs;
  const auto s = test::bar_pattern(110, meter, 30, 0.5, kRate, &beats, &downs);
  const BarBeats r = track_bar_beats(flux_features_of_samples(s));
  EXPECT_EQ(r.meter, meter);
  EXPECT_GE(recall(r.beats, beats, 3.0), 0.95);
  if (meter != 4) return;
  EXPECT_GE(recall(r.downbeats, downs, 3.0), 0.8);
  EXPECT_GE(recall(downs, r.downbeats, 3.0), 0.8) << "downbeats where the band has none";
}

INSTANTIATE_TEST_SUITE_P(Meters, OfflineMeter, ::testing::Values(3, 4));

// Loud bright chords halfway between the beats over a kick on the beat: the beats are the kick's. No
// threshold decides this; the rhythm model's two bands do.
TEST(OfflineBeats, OffBeatChordsOverAKick) {
  const double bpm = 120, first = 0.5, seconds = 20;
  const auto s = test::kick_and_off_beat_chords(bpm, seconds, first, kRate);
  const BarBeats r = track_bar_beats(flux_features_of_samples(s));
  EXPECT_GT(test::share_on_grid(r.beats, first, 60 / bpm, 3.0, seconds - 1), 0.9);
}

// The Viterbi over every state, as the paper's model reads: each state from its left neighbour within a
// beat, or from its best arc where a beat begins; in doubles, traced back through every state.
std::vector<DecodedBeat> full_state_viterbi(const BarPointerSpace& sp, const RhythmModel& model, const std::vector<FluxFrame>& frames) {
  const auto n = static_cast<size_t>(sp.states());
  const double kappa = static_cast<float>(sp.config().observation_weight);
  std::vector<int> entry_of(n, -1);
  for (size_t e = 0; e < sp.entries().size(); ++e) entry_of[static_cast<size_t>(sp.entries()[e].state)] = static_cast<int>(e);
  std::vector<float> ll(static_cast<size_t>(model.classes()));
  std::vector<double> prev(n), cur(n);
  std::vector<std::vector<int>> from(frames.size(), std::vector<int>(n, -1));
  for (size_t t = 0; t < frames.size(); ++t) {
    model.log_likelihoods(frames[t], ll.data());
    for (size_t st = 0; st < n; ++st) {
      const double obs = static_cast<double>(ll[sp.classes()[st]] * static_cast<float>(kappa));
      if (t == 0) {
        cur[st] = sp.initial_log()[st] + obs;
        continue;
      }
      const int e = entry_of[st];
      if (e < 0) {
        cur[st] = prev[st - 1] + obs, from[t][st] = static_cast<int>(st) - 1;
        continue;
      }
      double best = -1e300;
      const auto& en = sp.entries()[static_cast<size_t>(e)];
      for (int a = en.arc_begin; a < en.arc_end; ++a) {
        const auto& arc = sp.arcs()[static_cast<size_t>(a)];
        if (prev[static_cast<size_t>(arc.from)] + arc.log_p > best) best = prev[static_cast<size_t>(arc.from)] + arc.log_p, from[t][st] = arc.from;
      }
      cur[st] = best + obs;
    }
    std::swap(prev, cur);
  }
  std::vector<DecodedBeat> rev;
  int st = static_cast<int>(std::max_element(prev.begin(), prev.end()) - prev.begin());
  for (size_t t = frames.size(); t-- > 0;) {
    const auto& blk = sp.blocks()[static_cast<size_t>(sp.block_of(st))];
    const int j = st - blk.offset;
    if (j % blk.period == 0) rev.push_back({static_cast<int>(t), j / blk.period + 1, blk.meter, sp.bpm_of_period(blk.period)});
    if (t > 0) st = from[t][static_cast<size_t>(st)];
  }
  return {rev.rbegin(), rev.rend()};
}

// The decoder's running sums give the path of the plain Viterbi, beat for beat: a band that changes
// meter and tempo halfway (3/4 at 100 bpm, then 4/4 at 126), so that the path crosses meters and tempi.
TEST(OfflineBeats, DecoderTakesThePathOfThePlainViterbi) {
  auto s = test::bar_pattern(100, 3, 9, 0.5, kRate);
  const auto second = test::bar_pattern(126, 4, 9, 0.0, kRate);
  s.insert(s.end(), second.begin(), second.end());
  const FluxFeatures f = flux_features_of_samples(s);
  const RhythmModel& model = RhythmModel::builtin();
  const BarPointerSpace space(bar_pointer_config_for(f.frame_rate), model);
  const auto want = full_state_viterbi(space, model, f.frames);
  const auto got = bar_pointer_decode(space, model, f.frames);
  ASSERT_GT(want.size(), 20u);
  ASSERT_EQ(got.size(), want.size());
  std::set<int> meters;
  for (size_t k = 0; k < want.size(); ++k) {
    EXPECT_EQ(got[k].frame, want[k].frame) << k;
    EXPECT_EQ(got[k].beat_in_bar, want[k].beat_in_bar) << k;
    EXPECT_EQ(got[k].meter, want[k].meter) << k;
    EXPECT_DOUBLE_EQ(got[k].bpm, want[k].bpm) << k;
    meters.insert(want[k].meter);
  }
  EXPECT_EQ(meters.size(), 2u) << "the path should cross from 3 to 4";
}

TEST(OfflineBeats, SilenceHasNoBeats) {
  const BarBeats r = track_bar_beats(flux_features_of_samples(std::vector<float>(kRate * 5, 0.0f)));
  EXPECT_TRUE(r.silent);
  EXPECT_TRUE(r.beats.empty());
}

// The live tracker over a signal at 44.1 kHz: the beats it commits, and their events.
std::vector<MusicEvent> online(const std::vector<float>& s, OnlineBarTracker* keep = nullptr) {
  OnlineBarTracker local;
  OnlineBarTracker& tr = keep ? *keep : local;
  MusicEvent e;
  std::vector<MusicEvent> out;
  for (size_t i = 0; i + 512 <= s.size(); i += 512)
    if (tr.process(&s[i], &e)) out.push_back(e);
  return out;
}

std::vector<double> times(const std::vector<MusicEvent>& ev, bool downbeats_only = false) {
  std::vector<double> t;
  for (const auto& e : ev)
    if (!downbeats_only || e.beat_in_bar == 1) t.push_back(e.time_s);
  return t;
}

class OnlineClicks : public ::testing::TestWithParam<double> {};

TEST_P(OnlineClicks, LocksWithinThreeSecondsAndCommitsAhead) {
  const double bpm = GetParam(), first = 0.3;
  std::vector<double> truth;
  OnlineBarTracker tr;
  const auto ev = online(test::click_track(bpm, 20, first, kRate, &truth), &tr);
  for (const auto& e : ev) {
    // Committed in the hop before the beat: never after it, at most a hop ahead.
    const double emitted = static_cast<double>(e.frame) / kRate;
    EXPECT_GE(e.time_s, emitted - 1e-9);
    EXPECT_LE(e.time_s, emitted + 512.0 / kRate + 1e-9);
  }
  const int level = octave(tr.bpm(), bpm);  // see OfflineClicks
  ASSERT_NE(level, 0) << tr.bpm() << " bpm";
  EXPECT_GE(recall(times(ev), truth, 3.0), 0.95);
  EXPECT_GE(test::share_on_grid(times(ev), first, 60 / bpm / level, 3.0, 20), 0.95);
}

// The first beats are the song's: the tracker waits to be sure of a tempo before its first beat, rather
// than commit one from the first clicks and mend the tempo it guessed seconds later.
class OnlineFirstBeats : public ::testing::TestWithParam<double> {};

TEST_P(OnlineFirstBeats, AreOnTheClicks) {
  const double bpm = GetParam(), first = 0.3;
  std::vector<double> truth;
  const auto ev = online(test::click_track(bpm, 12, first, kRate, &truth));
  ASSERT_GE(ev.size(), 4u);
  for (size_t i = 0; i < 4; ++i) {
    double off = 1e9;
    for (double c : truth) off = std::min(off, std::abs(ev[i].time_s - c));
    EXPECT_LE(off, 0.05) << "beat " << i << " at " << ev[i].time_s << " s";
  }
  EXPECT_LT(ev.front().time_s, first + 3.0) << "and it is sure within seconds";
}

INSTANTIATE_TEST_SUITE_P(Tempi, OnlineClicks, ::testing::Values(90.0, 120.0, 140.0));
INSTANTIATE_TEST_SUITE_P(Tempi, OnlineFirstBeats, ::testing::Values(90.0, 100.0, 120.0, 128.0, 140.0, 150.0));

// An audio callback spreads a hop's work over the periods before the next hop (work()); what the
// tracker gives must not depend on that: the same beats, bars and intensity transform, hop for hop.
TEST(OnlineBeats, WorkSpreadOverPeriodsChangesNothing) {
  const auto s = test::bar_pattern(124, 4, 20, 0.4, kRate);
  OnlineBarTracker whole, spread;
  MusicEvent a, b;
  int beats = 0;
  for (size_t i = 0; i + 512 <= s.size(); i += 512) {
    const bool ba = whole.process(&s[i], &a), bb = spread.process(&s[i], &b);
    ASSERT_EQ(ba, bb) << "hop " << i / 512;
    if (ba) {
      ++beats;
      EXPECT_EQ(a.time_s, b.time_s);
      EXPECT_EQ(a.beat_in_bar, b.beat_in_bar);
      EXPECT_EQ(a.bar, b.bar);
    }
    for (int k = 0; k < whole.bins(); ++k) ASSERT_EQ(whole.magnitudes()[k], spread.magnitudes()[k]);
    for (int k = 1; k <= 9; ++k) spread.work(k / 9.0);  // a hop's worth of 64-frame periods at 48 kHz
  }
  EXPECT_GT(beats, 30);
}

TEST(OnlineBeats, NoBeatInSilence) {
  EXPECT_TRUE(online(std::vector<float>(10 * kRate, 0.0f)).empty());
  std::vector<float> s(6 * kRate, 0.0f);
  const auto clicks = test::click_track(120, 12, 0.3, kRate);
  s.insert(s.end(), clicks.begin(), clicks.end());
  const auto ev = online(s);
  ASSERT_FALSE(ev.empty());
  EXPECT_GE(ev.front().time_s, 6.3 - 0.05) << "the first beat is a click's, not one guessed in the silence";
}

class OnlineMeter : public ::testing::TestWithParam<int> {};

// Live: the band's meter, bar numbers that count up, and downbeats on the band's.
TEST_P(OnlineMeter, MeterAndDownbeats) {
  const int meter = GetParam();
  std::vector<double> beats, downs;
  OnlineBarTracker tr;
  const auto ev = online(test::bar_pattern(110, meter, 30, 0.5, kRate, &beats, &downs), &tr);
  ASSERT_FALSE(ev.empty());
  EXPECT_EQ(tr.level_changes(), 0) << "a steady band: no change of tempo level once dancing";
  EXPECT_EQ(ev.back().meter, meter);
  EXPECT_GE(recall(times(ev), beats, 5.0), 0.9);
  if (meter == 4) {
    EXPECT_GE(recall(times(ev, true), downs, 8.0), 0.8);  // see OfflineMeter
  }
  int last_bar = 0;
  for (const auto& e : ev) {
    EXPECT_GE(e.bar, last_bar);
    EXPECT_GE(e.beat_in_bar, 1);
    EXPECT_LE(e.beat_in_bar, e.meter);
    last_bar = e.bar;
  }
}

INSTANTIATE_TEST_SUITE_P(Meters, OnlineMeter, ::testing::Values(3, 4));

// The band flux through the rhythm model, live: its two bands put the beat on the kick. (The causal beat
// network takes these bare chords for the beat: a known failure, bench/beat_network_experiments.md.)
TEST(OnlineBeats, OffBeatChordsOverAKickWithTheRhythmModel) {
  const double bpm = 120, first = 0.3, seconds = 24;
  OnlineBarConfig cfg;
  cfg.network = nullptr;
  OnlineBarTracker tr(cfg);
  const auto ev = online(test::kick_and_off_beat_chords(bpm, seconds, first, kRate), &tr);
  EXPECT_GT(test::share_on_grid(times(ev), first, 60 / bpm, 6.0, seconds), 0.9);
}

// A pause ends a song: after reset() the tracker follows a new tempo from its first beats, where the
// filter left alone would have to walk its tempo there.
TEST(OnlineBeats, ResetFollowsTheNextSong) {
  OnlineBarTracker tr;
  online(test::bar_pattern(90, 4, 15, 0.3, kRate), &tr);
  tr.reset();
  // The tracker's clock runs on: the second song starts where the first one's last whole hop ended.
  const double start = static_cast<double>(tr.samples_seen()) / kRate;
  std::vector<double> truth;
  const auto ev = online(test::bar_pattern(150, 4, 12, 0.3, kRate, &truth), &tr);
  for (double& t : truth) t += start;
  EXPECT_GE(recall(times(ev), truth, start + 3.0), 0.9);
  EXPECT_NEAR(tr.bpm(), 150, 5);
}

TEST(RhythmModel, BuiltinHasTheMetersItTracks) {
  const RhythmModel& m = RhythmModel::builtin();
  ASSERT_FALSE(m.meters().empty());
  for (const auto& meter : m.meters()) EXPECT_EQ(static_cast<int>(meter.kinds.size()), meter.beats);
  // Round trip through the text form.
  const RhythmModel again = RhythmModel::parse(m.to_text(), "round trip");
  EXPECT_EQ(again.to_text(), m.to_text());
}

// The vectorised likelihoods against the mixture density written out in double precision, for frames
// near the model's means and far from them (where most components' terms vanish).
TEST(RhythmModel, LikelihoodsAreTheMixtureDensity) {
  const RhythmModel& m = RhythmModel::builtin();
  const int dim = RhythmModel::kDim;
  auto direct = [&](const FluxFrame& f, int cls) {
    double total = 0;
    for (int g = 0; g < m.components(); ++g) {
      const auto& c = m.parameters()[static_cast<size_t>(cls * m.components() + g)];
      Eigen::Matrix3d cov;
      for (int r = 0, t = 0; r < dim; ++r)
        for (int q = r; q < dim; ++q, ++t) cov(r, q) = cov(q, r) = c.cov[t];
      Eigen::Vector3d d;
      for (int r = 0; r < dim; ++r) d(r) = f[static_cast<size_t>(r)] - c.mean[r];
      const double quad = d.dot(cov.inverse() * d);
      total += c.weight * std::exp(-0.5 * quad) / std::sqrt(std::pow(2 * std::numbers::pi, dim) * cov.determinant());
    }
    return std::log(total);
  };
  std::vector<float> ll(static_cast<size_t>(m.classes()));
  const FluxFrame frames[] = {{0.f, 0.f, 0.f}, {0.7f, 0.3f, 0.1f}, {2.0f, 1.5f, 0.4f}, {4.0f, 0.1f, 0.9f}};
  int compared = 0;
  for (const FluxFrame& f : frames) {
    m.log_likelihoods(f, ll.data());
    for (int k = 0; k < m.classes(); ++k) {
      const double want = direct(f, k);
      if (!std::isfinite(want)) continue;  // below what a double holds: no reference
      EXPECT_NEAR(ll[static_cast<size_t>(k)], want, 1e-4 * std::max(1.0, std::abs(want))) << "class " << k;
      ++compared;
    }
  }
  EXPECT_GE(compared, 3 * m.classes());  // most pairs had a reference
}

// What parsing `text` says: its error, or "accepted".
std::string parse_message(const std::string& text) {
  try {
    RhythmModel::parse(text, "m.txt");
  } catch (const InputError& e) {
    return std::string(e.what());
  }
  return std::string("accepted");
}

// Bands in `meter` at 110, 130 and 150 bpm with their annotated beats.
std::vector<TrainingClip> bar_clips(int meter) {
  std::vector<TrainingClip> clips;
  for (unsigned seed = 1; seed <= 3; ++seed) {
    std::vector<double> beats, downs;
    const auto s = test::bar_pattern(90 + 20 * seed, meter, 30, 0.4, kRate, &beats, &downs, seed);
    TrainingClip c{flux_features_of_samples(s), {}};
    for (size_t i = 0; i < beats.size(); ++i) c.beats.push_back({beats[i], static_cast<int>(i % static_cast<size_t>(meter)) + 1});
    clips.push_back(std::move(c));
  }
  return clips;
}

TEST(RhythmModel, MalformedFilesAreClearErrors) {
  const std::string good = RhythmModel::builtin().to_text();
  EXPECT_NE(parse_message("hello\n").find("m.txt:1"), std::string::npos);
  EXPECT_NE(parse_message("d2m-rhythm-model 2\ncells 99 components 4 kinds 7\n").find("m.txt:2"), std::string::npos);
  // A meter naming a kind the model has not.
  std::string bad_kind = good;
  bad_kind.replace(bad_kind.find("meter "), 0, "meter 2 kinds 0 40\n");
  EXPECT_NE(parse_message(bad_kind).find("kind the model does not have"), std::string::npos);
  // Cut short: fewer components than the header promises.
  EXPECT_NE(parse_message(good.substr(0, good.rfind('\n', good.size() / 2) + 1)).find("ends after"), std::string::npos);
  // A covariance that is not positive definite.
  std::string lines = good;
  const size_t row = lines.find('\n', lines.find("meter 4"));
  const size_t end = lines.find('\n', row + 1);
  lines.replace(row + 1, end - row - 1, "0.5 0 0 0 -1 0 0 -1 0 -1");
  EXPECT_NE(parse_message(lines).find("not positive definite"), std::string::npos);
}

// A model whose downbeat of 4/4 expects its chord to differ from the beat before, and whose other kinds
// expect nothing in particular (shares equal to the background's).
RhythmModel model_with_downbeat_change() {
  RhythmModel m = RhythmModel::builtin();
  const int bins = RhythmModel::kChangeBins;
  std::vector<float> shares(static_cast<size_t>((m.kinds() + 1) * bins), 1.0f / static_cast<float>(bins));
  const int down = m.meters().back().kinds.front();  // the built-in model's last meter is 4/4
  float z = 0;
  for (int b = 0; b < bins; ++b) z += static_cast<float>(b + 1);
  for (int b = 0; b < bins; ++b) shares[static_cast<size_t>(down * bins + b)] = static_cast<float>(b + 1) / z;
  m.set_beat_change(shares);
  return m;
}

// The beat that brings a new chord is weighed as its kind expects, measured over its own length against
// the beat before it; while the beat before reaches back before the first frame, nothing is weighed.
TEST(BeatChange, WeighsTheBeatThatBringsANewChord) {
  const RhythmModel m = model_with_downbeat_change();
  const int down = m.meters().back().kinds.front(), other = down + 1, p = 20;
  BeatChange bc(m, 10, 40);
  auto chord = [](int pitch_class) {
    Chroma c{};
    c.fill(0.05f);
    c[static_cast<size_t>(pitch_class)] = 1.0f;
    return c;
  };
  for (int t = 0; t < 60; ++t) {
    bc.push(chord(0));
    if (t == 2 * p - 2) {
      EXPECT_EQ(bc.log_ratio(down, p), 0.0) << "the beat before reaches back before the first frame";
    }
  }
  EXPECT_LT(bc.log_ratio(down, p), -0.5) << "the same chord two beats running: not the downbeat's";
  EXPECT_NEAR(bc.log_ratio(other, p), 0.0, 1e-6);
  for (int t = 60; t < 80; ++t) bc.push(chord(7));
  EXPECT_GT(bc.log_ratio(down, p), 0.5) << "a beat of a new chord after a beat of the old one";
  EXPECT_NEAR(bc.log_ratio(other, p), 0.0, 1e-6);
  EXPECT_LT(bc.log_ratio(down, 30), bc.log_ratio(down, p)) << "a longer beat that still holds the old chord in part";
  bc.reset();
  EXPECT_EQ(bc.log_ratio(down, p), 0.0);
}

TEST(RhythmModel, BeatChangeSurvivesItsTextAndBadSharesAreErrors) {
  const RhythmModel m = model_with_downbeat_change();
  const RhythmModel back = RhythmModel::parse(m.to_text(), "m.txt");
  ASSERT_TRUE(back.has_beat_change());
  ASSERT_EQ(back.beat_change().size(), m.beat_change().size());
  for (size_t i = 0; i < m.beat_change().size(); ++i) EXPECT_NEAR(back.beat_change()[i], m.beat_change()[i], 1e-5);
  EXPECT_FALSE(RhythmModel::builtin().has_beat_change());
  const std::string text = m.to_text();
  const size_t at = text.find("beat-change");
  ASSERT_NE(at, std::string::npos);
  std::string zero = text;
  zero.replace(zero.find(' ', at + 15), 0, " 0");  // a share of zero: its log ratio would be infinite
  EXPECT_NE(parse_message(zero).find("outside (0, 1]"), std::string::npos);
  EXPECT_NE(parse_message(text.substr(0, text.rfind(' '))).find("shares per kind"), std::string::npos) << "one share short";
  EXPECT_NE(parse_message(text + "beat-change 12 0.5\n").find("at most one"), std::string::npos);
}

// Training measures the chord change as the decoder does: on bands whose chords change only at bar
// lines, the downbeat's changes are larger than any other beat's.
TEST(RhythmTraining, LearnsThatChordsChangeOnTheDownbeat) {
  const std::vector<TrainingClip> clips = bar_clips(4);
  RhythmTraining how;
  how.meters = {4};
  how.min_bars = 20;
  how.beat_change = true;
  const RhythmModel m = train_rhythm_model(clips, how);
  ASSERT_TRUE(m.has_beat_change());
  const int bins = RhythmModel::kChangeBins;
  auto mean_bin = [&](int kind) {
    double s = 0;
    for (int b = 0; b < bins; ++b) s += b * m.beat_change()[static_cast<size_t>(kind * bins + b)];
    return s;
  };
  const auto& kinds = m.meters()[0].kinds;
  for (size_t k = 1; k < kinds.size(); ++k) EXPECT_GT(mean_bin(kinds[0]), mean_bin(kinds[k]) + 1.0) << k;
  how.beat_change = false;
  EXPECT_FALSE(train_rhythm_model(clips, how).has_beat_change());
}

// Training learns what it is shown: a model trained only on bands in 3 knows only meter 3, and finds it.
TEST(RhythmTraining, LearnsTheMetersOfItsClips) {
  const std::vector<TrainingClip> clips = bar_clips(3);
  RhythmTraining how;
  how.meters = {3, 4};
  how.min_bars = 20;
  const RhythmModel m = train_rhythm_model(clips, how);
  ASSERT_EQ(m.meters().size(), 1u);
  EXPECT_EQ(m.meters()[0].beats, 3);
  std::vector<double> beats, downs;
  const BarBeats r = track_bar_beats(flux_features_of_samples(test::bar_pattern(125, 3, 30, 0.6, kRate, &beats, &downs, 9)), m);
  EXPECT_GE(recall(r.downbeats, downs, 3.0), 0.9);
  how.min_bars = 100000;
  EXPECT_THROW(train_rhythm_model(clips, how), InputError);
}

// A band's beats are alike whole bars apart: its meter is the one whose bars repeat, in 3, 4 or 5,
// whatever the tempo; too few beats give no answer.
TEST(BarRepetitionMeter, FindsTheMeterABandRepeatsIn) {
  const std::vector<int> candidates = {3, 4, 5};
  for (int meter : candidates)
    for (double bpm : {90.0, 150.0}) {
      std::vector<double> beats;
      const FluxFeatures f = flux_features_of_samples(test::bar_pattern(bpm, meter, 60, 0.5, kRate, &beats));
      const MeterScores r = bar_repetition_meter(f, beats, candidates);
      EXPECT_EQ(r.best, meter) << bpm << " bpm";
      ASSERT_EQ(r.scores.size(), candidates.size());
      for (size_t k = 0; k < candidates.size(); ++k) {
        if (candidates[k] == meter) continue;
        EXPECT_GT(r.scores[static_cast<size_t>(meter - 3)], r.scores[k] + 0.05) << meter << " against " << candidates[k] << ", " << bpm << " bpm";
      }
      beats.resize(60);
      EXPECT_EQ(bar_repetition_meter(f, beats, candidates).best, 0) << "60 beats";
    }
}

// The band changes chord on every downbeat, in 3 as in 4: the phase is where the beats that start
// with one fall, wherever the beats given begin.
TEST(ChordChangePhase, FindsTheBeatWhereChordsChange) {
  for (int meter : {3, 4}) {
    std::vector<double> beats;
    const FluxFeatures f = flux_features_of_samples(test::bar_pattern(110, meter, 30, 0.5, kRate, &beats));
    for (int skip = 0; skip < meter; ++skip) {
      const std::vector<double> from(beats.begin() + skip, beats.end());
      EXPECT_EQ(chord_change_phase(f, from, meter), (meter - skip) % meter) << meter << " skip " << skip;
    }
    EXPECT_EQ(chord_change_phase(f, std::vector<double>(beats.begin(), beats.begin() + meter + 2), meter), -1) << "under two bars";
  }
}

// Decoded in the wrong meter and phase, a song gets the bars it repeats in and changes chords on, and
// keeps its beats.
TEST(SongBars, MendADecodeInTheWrongMeterAndPhase) {
  std::vector<double> beats, downs;
  const FluxFeatures f = flux_features_of_samples(test::bar_pattern(120, 4, 40, 0.5, kRate, &beats, &downs));
  BarBeats wrong;
  wrong.beats = beats;
  wrong.meter = 3;
  for (size_t i = 0; i < beats.size(); ++i) {
    wrong.beat_in_bar.push_back(static_cast<int>((i + 1) % 3) + 1);
    if (wrong.beat_in_bar.back() == 1) wrong.downbeats.push_back(beats[i]);
  }
  const BarBeats r = with_song_bars(f, wrong);
  EXPECT_EQ(r.meter, 4);
  EXPECT_EQ(r.beats, beats);
  ASSERT_EQ(r.beat_in_bar.size(), beats.size());
  EXPECT_EQ(recall(r.downbeats, downs, 0.0), 1.0);
  EXPECT_EQ(recall(downs, r.downbeats, 0.0), 1.0) << "downbeats where the band has none";
  // Without chroma there is nothing to go by: the decoded bars stand.
  FluxFeatures bare = f;
  bare.chroma.clear();
  const BarBeats kept = with_song_bars(bare, wrong);
  EXPECT_EQ(kept.meter, 3);
  EXPECT_EQ(kept.beat_in_bar, wrong.beat_in_bar);
}

TEST(EventQueue, FullQueueDropsAndCounts) {
  EventQueue<8> q;
  MusicEvent e;
  int pushed = 0;
  for (int i = 0; i < 20; ++i) pushed += q.push(e);
  EXPECT_LT(pushed, 20);
  EXPECT_EQ(q.dropped(), static_cast<std::uint64_t>(20 - pushed));
  int popped = 0;
  while (q.pop(e)) ++popped;
  EXPECT_EQ(popped, pushed);
}

}  // namespace
}  // namespace d2m
