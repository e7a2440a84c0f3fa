#pragma once
// A temporal convolutional network that turns the log-magnitude spectrogram (BandFlux::band_magnitudes)
// into beat and downbeat activations, after Davies & Böck, "Temporal convolutional networks for musical
// audio beat tracking" (EUSIPCO 2019) and Böck, Davies & Knees, "Multi-task learning of tempo and beat"
// (ISMIR 2019). Per frame the input is the bands and their half-wave rectified rise over the frame
// before (the rise is what an onset is; the bands say what sounds). A convolution over three frames
// maps them to `channels`, then residual blocks of dilated convolutions (dilation 1, 2, 4, ...) see
// further and further: with kernel 3 and 9 blocks, about 12 s. The output is a softmax over (no beat,
// beat, downbeat).
//
// The same weights run two ways. A causal network's taps are the frame and those before it, so it runs
// frame by frame in the audio callback (BeatNetworkStream: allocation-free, bounded). A non-causal one
// (offline) looks as far ahead as behind and runs over a whole song at once (beat_activations).
// Trained by scripts/beat_network/train.py, which writes the text form parse() reads; the input's
// normalisation is folded into the first layer.
#include <string>
#include <vector>

namespace d2m {

class BeatNetwork {
 public:
  struct Conv {        // out = sum over taps k of weight[k] * in(t + offset(k)) + bias
    int in = 0, out = 0, taps = 0, dilation = 1;
    std::vector<float> weight;  // [tap][out][in], row-major per tap
    std::vector<float> bias;    // [out]
  };

  static constexpr int kOutputs = 3;  // no beat, beat, downbeat

  BeatNetwork() = default;
  // The text form written by scripts/beat_network/train.py. Throws InputError naming `where`.
  static BeatNetwork parse(const std::string& text, const std::string& where);
  static BeatNetwork load(const std::string& path);
  // The networks d2m builds in (data/beat-network/): non-causal for offline, causal for live.
  static const BeatNetwork& builtin_offline();
  static const BeatNetwork& builtin_live();
  // Whether d2m was built with both (a build without data/beat-network/'s weights falls back on the
  // rhythm model).
  static bool has_builtin();

  bool causal() const { return causal_; }
  // Seconds to add to a decoded beat so that it sits on the onset it hears: the annotations the network
  // learnt from mark note-ons, which sampled instruments sound a few milliseconds later, so it learnt to
  // fire early. Measured on click tracks after training (scripts/beat_network/train.py) and stored with
  // the weights, as the rhythm model stores its own.
  double offset_s() const { return offset_s_; }
  int bands() const { return bands_; }
  int channels() const { return input_.out; }
  // Frames before (and, non-causal, after) a frame that its activation depends on.
  int receptive_frames() const;
  const Conv& input_layer() const { return input_; }
  const std::vector<Conv>& dilated() const { return dilated_; }
  const std::vector<Conv>& mixing() const { return mixing_; }
  const Conv& output_layer() const { return output_; }
  // Where tap k of a layer of dilation d reads, relative to the frame it computes.
  int tap_offset(int k, int taps, int dilation) const { return causal_ ? (k - (taps - 1)) * dilation : (k - (taps - 1) / 2) * dilation; }

 private:
  bool causal_ = true;
  int bands_ = 0;
  double offset_s_ = 0;
  Conv input_;                // (2 bands) -> channels, ELU
  std::vector<Conv> dilated_;  // per block: channels -> channels, ELU
  std::vector<Conv> mixing_;   // per block: 1x1, channels -> channels, added to the block's input
  Conv output_;               // channels -> kOutputs, softmax
};

// Per frame (no beat, beat, downbeat) probabilities for a whole spectrogram (`frames` rows of
// net.bands() floats), causal or not. Allocates; for offline use.
std::vector<float> beat_activations(const BeatNetwork& net, const float* spectrogram, int frames);

// The causal network frame by frame. Everything allocated at construction; process() allocates
// nothing, and costs the same every frame.
class BeatNetworkStream {
 public:
  explicit BeatNetworkStream(const BeatNetwork& net);  // net must be causal and outlive the stream
  // One spectrogram frame of bands() floats in; its (no beat, beat, downbeat) probabilities out.
  void process(const float* bands, float out[BeatNetwork::kOutputs]);
  void reset();
  // The network looks at the present frame and the past only: it adds no latency of its own.
  static constexpr int latency_frames() { return 0; }

 private:
  const BeatNetwork& net_;
  std::vector<float> prev_bands_;
  // Per layer, a ring of its input's last frames (as many as its taps reach back, plus one).
  struct Ring {
    int frames = 0, at = 0;
    std::vector<float> data;  // frames x width
  };
  std::vector<Ring> rings_;  // the input layer's, then one per block
  std::vector<float> x_, h_, u_, logits_;
};

}  // namespace d2m
