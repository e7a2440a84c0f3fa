// The beat network's forward pass (rt/beat/beat_network) and the bar pointer's observations from its
// activations (rt/beat/beat_activation_model), on networks and activations made here. That d2m's forward
// pass equals the training framework's is checked by scripts/beat_network/train.py --check (ctest
// BeatNetwork.TrainingCheck).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "rt/beat/bar_pointer.hpp"
#include "rt/beat/beat_activation_model.hpp"
#include "rt/beat/beat_network.hpp"
#include "rt/core/error.hpp"

namespace {
using d2m::BeatNetwork;

// A network of random weights in the text form the training script writes.
std::string random_network(bool causal, int bands, int channels, int blocks, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.0f, 0.4f);
  std::ostringstream s;
  s << "d2m-beat-network 1\ncausal " << causal << "\nbands " << bands << "\nchannels " << channels << "\nblocks " << blocks << "\noffset_ms 12\n";
  auto conv = [&](const char* name, int in, int out, int taps, int dil) {
    s << "conv " << name << " " << in << " " << out << " " << taps << " " << dil << "\n";
    for (int i = 0; i < taps * out * in; ++i) s << g(rng) / std::sqrt(static_cast<float>(in)) << (i + 1 == taps * out * in ? "\n" : " ");
    for (int i = 0; i < out; ++i) s << g(rng) << (i + 1 == out ? "\n" : " ");
  };
  conv("input", 2 * bands, channels, 3, 1);
  for (int b = 0; b < blocks; ++b) conv("dilated", channels, channels, 3, 1 << b), conv("mixing", channels, channels, 1, 1);
  conv("output", channels, 3, 1, 1);
  return s.str();
}

std::vector<float> random_spectrogram(int frames, int bands, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 3.0f);
  std::vector<float> s(static_cast<size_t>(frames * bands));
  for (float& v : s) v = u(rng);
  return s;
}
}  // namespace

TEST(BeatNetwork, ParsesItsTextAndRefusesMalformedOnes) {
  const std::string good = random_network(true, 5, 4, 3, 1);
  const BeatNetwork n = BeatNetwork::parse(good, "test");
  EXPECT_TRUE(n.causal());
  EXPECT_EQ(n.bands(), 5);
  EXPECT_EQ(n.channels(), 4);
  EXPECT_EQ(n.dilated().size(), 3u);
  EXPECT_EQ(n.receptive_frames(), 2 * (1 + 1 + 2 + 4));
  EXPECT_DOUBLE_EQ(n.offset_s(), 0.012);
  EXPECT_THROW(BeatNetwork::parse(good.substr(0, good.size() / 2), "test"), d2m::InputError);  // cut short
  EXPECT_THROW(BeatNetwork::parse("hello", "test"), d2m::InputError);
  std::string nan = good;
  const size_t w = nan.find('\n', nan.find("conv input")) + 1;
  nan.replace(w, nan.find(' ', w) - w, "nan");
  EXPECT_THROW(BeatNetwork::parse(nan, "test"), d2m::InputError);
  std::string wrong = good;  // a block whose width does not fit the layers around it
  wrong.replace(wrong.find("conv mixing 4 4"), 15, "conv mixing 4 5");
  EXPECT_THROW(BeatNetwork::parse(wrong, "test"), d2m::InputError);
  EXPECT_THROW(BeatNetwork::parse(good + " 1", "test"), d2m::InputError);  // text after the end
}

TEST(BeatNetwork, FrameByFrameEqualsTheWholeSongAtOnce) {
  const BeatNetwork n = BeatNetwork::parse(random_network(true, 6, 8, 4, 2), "test");
  const int T = 300;
  const std::vector<float> spec = random_spectrogram(T, 6, 3);
  const std::vector<float> batch = d2m::beat_activations(n, spec.data(), T);
  d2m::BeatNetworkStream stream(n);
  float max_err = 0;
  for (int t = 0; t < T; ++t) {
    float p[3];
    stream.process(&spec[static_cast<size_t>(t * 6)], p);
    EXPECT_NEAR(p[0] + p[1] + p[2], 1.0f, 1e-5f);
    for (int k = 0; k < 3; ++k) max_err = std::max(max_err, std::abs(p[k] - batch[static_cast<size_t>(t * 3 + k)]));
  }
  EXPECT_LT(max_err, 1e-5f);
  // After a reset the stream starts as new.
  stream.reset();
  float p[3];
  stream.process(&spec[0], p);
  EXPECT_NEAR(p[1], batch[1], 1e-5f);
  // A non-causal network cannot stream.
  EXPECT_THROW(d2m::BeatNetworkStream(BeatNetwork::parse(random_network(false, 6, 8, 4, 2), "test")), d2m::InputError);
}

TEST(BeatNetwork, OnlyTheNonCausalOneHearsTheFuture) {
  const int T = 200, at = 120;
  std::vector<float> spec = random_spectrogram(T, 4, 5), changed = spec;
  for (int b = 0; b < 4; ++b) changed[static_cast<size_t>(at * 4 + b)] += 2.0f;
  for (const bool causal : {true, false}) {
    const BeatNetwork n = BeatNetwork::parse(random_network(causal, 4, 6, 3, 7), "test");
    const std::vector<float> a = d2m::beat_activations(n, spec.data(), T), b = d2m::beat_activations(n, changed.data(), T);
    float before = 0, after = 0;
    for (int t = 0; t < T; ++t)
      for (int k = 0; k < 3; ++k) (t < at ? before : after) = std::max(t < at ? before : after, std::abs(a[static_cast<size_t>(t * 3 + k)] - b[static_cast<size_t>(t * 3 + k)]));
    EXPECT_GT(after, 1e-4f) << "causal " << causal;
    if (causal) EXPECT_EQ(before, 0.0f);
    else EXPECT_GT(before, 1e-4f);
    // Non-causal: no further back than its reach.
    if (!causal) {
      float far = 0;
      for (int t = 0; t < at - n.receptive_frames(); ++t)
        for (int k = 0; k < 3; ++k) far = std::max(far, std::abs(a[static_cast<size_t>(t * 3 + k)] - b[static_cast<size_t>(t * 3 + k)]));
      EXPECT_EQ(far, 0.0f);
    }
  }
}

TEST(BeatActivations, TheBarPointerFollowsTheirBeatsAndDownbeats) {
  // Activations as a network sure of a 3/4 at 132 bpm would give them: a beat every 0.4545 s, the first
  // of every three a downbeat, blurred over a frame either side, over a floor of doubt.
  const double fps = 44100.0 / 512, period = 60.0 / 132 * fps;
  const int T = static_cast<int>(20 * fps);
  std::vector<float> act(static_cast<size_t>(T) * 3);
  for (int t = 0; t < T; ++t) act[static_cast<size_t>(t * 3)] = 0.96f, act[static_cast<size_t>(t * 3 + 1)] = 0.02f, act[static_cast<size_t>(t * 3 + 2)] = 0.02f;
  std::vector<double> truth;
  for (int k = 0; 10 + k * period < T - 2; ++k) {
    const double x = 10 + k * period;
    truth.push_back(x);
    const int c = static_cast<int>(std::lround(x));
    for (int d = -1; d <= 1; ++d) {
      float* p = &act[static_cast<size_t>((c + d) * 3)];
      const float s = d == 0 ? 0.9f : 0.3f;
      p[k % 3 == 0 ? 2 : 1] = s, p[k % 3 == 0 ? 1 : 2] = 0.02f, p[0] = 1 - s - 0.02f;
    }
  }
  const d2m::RhythmModel& m = d2m::builtin_activation_structure();
  d2m::BarPointerConfig cfg;
  cfg.frame_rate = fps;
  cfg.observation_weight = 1.0;
  const d2m::BarPointerSpace space(cfg, m);
  d2m::BarPointerViterbi v(space, m);
  std::vector<float> ll(static_cast<size_t>(m.classes()));
  for (int t = 0; t < T; ++t) {
    d2m::activation_log_likelihoods(&act[static_cast<size_t>(t * 3)], m.cells(), ll.data());
    v.push_scored(ll.data());
  }
  const std::vector<d2m::DecodedBeat> beats = v.finish();
  ASSERT_GE(beats.size(), truth.size() - 1);
  int matched = 0, downbeats_right = 0;
  for (const d2m::DecodedBeat& b : beats)
    for (size_t k = 0; k < truth.size(); ++k)
      if (std::abs(b.frame - truth[k]) <= 1.5) {
        ++matched;
        EXPECT_EQ(b.meter, 3);
        if ((b.beat_in_bar == 1) == (k % 3 == 0)) ++downbeats_right;
      }
  EXPECT_GE(matched, static_cast<int>(truth.size()) - 1);
  EXPECT_GE(downbeats_right, matched - 1);
}
