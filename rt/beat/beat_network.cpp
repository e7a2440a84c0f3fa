#include "beat_network.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "rt/core/error.hpp"

namespace d2m {

namespace {
using NetworkRowMat = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using NetworkMapW = Eigen::Map<const NetworkRowMat>;
using NetworkMapV = Eigen::Map<const Eigen::VectorXf>;

// Reads whitespace-separated tokens and numbers, saying where a malformed file went wrong.
class NetworkText {
 public:
  NetworkText(const std::string& text, const std::string& where) : s_(text.c_str()), where_(where) {}
  std::string word() {
    skip();
    const char* b = s_;
    while (*s_ && !std::isspace(static_cast<unsigned char>(*s_))) ++s_;
    if (b == s_) fail("ends early");
    return std::string(b, s_);
  }
  long integer(long lo, long hi, const char* what) {
    const std::string w = word();
    char* end = nullptr;
    errno = 0;
    const long v = std::strtol(w.c_str(), &end, 10);
    if (errno || *end || v < lo || v > hi) fail(std::string(what) + " \"" + w + "\" is not a whole number from " + std::to_string(lo) + " to " + std::to_string(hi));
    return v;
  }
  void floats(std::vector<float>& out, size_t n) {
    out.resize(n);
    for (size_t i = 0; i < n; ++i) {
      skip();
      char* end = nullptr;
      const float v = std::strtof(s_, &end);
      if (end == s_ || !std::isfinite(v)) fail("weight " + std::to_string(i + 1) + " of " + std::to_string(n) + " is missing or not a finite number");
      out[i] = v;
      s_ = end;
    }
  }
  void expect(const std::string& w) {
    const std::string got = word();
    if (got != w) fail("expected \"" + w + "\", found \"" + got + "\"");
  }
  bool at_end() {
    skip();
    return *s_ == 0;
  }
  [[noreturn]] void fail(const std::string& what) const { throw InputError(where_ + ": not a beat network: " + what); }

 private:
  void skip() {
    while (*s_ && std::isspace(static_cast<unsigned char>(*s_))) ++s_;
  }
  const char* s_;
  std::string where_;
};

BeatNetwork::Conv read_network_conv(NetworkText& r, const char* name, int in, int out, int taps) {
  r.expect("conv");
  r.expect(name);
  BeatNetwork::Conv c;
  c.in = static_cast<int>(r.integer(1, 4096, "inputs"));
  c.out = static_cast<int>(r.integer(1, 4096, "outputs"));
  c.taps = static_cast<int>(r.integer(1, 15, "taps"));
  c.dilation = static_cast<int>(r.integer(1, 4096, "dilation"));
  if ((in && c.in != in) || (out && c.out != out) || (taps && c.taps != taps))
    r.fail(std::string("layer ") + name + " is " + std::to_string(c.in) + " -> " + std::to_string(c.out) + " with " + std::to_string(c.taps) +
           " taps, which does not fit the layers around it");
  r.floats(c.weight, static_cast<size_t>(c.taps) * static_cast<size_t>(c.out) * static_cast<size_t>(c.in));
  r.floats(c.bias, static_cast<size_t>(c.out));
  return c;
}

inline float network_elu(float x) { return x > 0 ? x : std::expm1(x); }

void network_softmax3(const float* z, float* p) {
  const float m = std::max({z[0], z[1], z[2]});
  float e[3], s = 0;
  for (int i = 0; i < 3; ++i) s += e[i] = std::exp(z[i] - m);
  for (int i = 0; i < 3; ++i) p[i] = e[i] / s;
}
}  // namespace

BeatNetwork BeatNetwork::parse(const std::string& text, const std::string& where) {
  NetworkText r(text, where);
  r.expect("d2m-beat-network");
  if (r.integer(1, 1, "version") != 1) r.fail("unknown version");
  BeatNetwork n;
  r.expect("causal");
  n.causal_ = r.integer(0, 1, "causal") == 1;
  r.expect("bands");
  n.bands_ = static_cast<int>(r.integer(1, 1024, "bands"));
  r.expect("channels");
  const int ch = static_cast<int>(r.integer(1, 1024, "channels"));
  r.expect("blocks");
  const int blocks = static_cast<int>(r.integer(0, 16, "blocks"));
  r.expect("offset_ms");
  n.offset_s_ = static_cast<double>(r.integer(-200, 200, "offset_ms")) / 1000.0;
  n.input_ = read_network_conv(r, "input", 2 * n.bands_, ch, 0);
  for (int b = 0; b < blocks; ++b) {
    n.dilated_.push_back(read_network_conv(r, "dilated", ch, ch, 0));
    n.mixing_.push_back(read_network_conv(r, "mixing", ch, ch, 1));
  }
  n.output_ = read_network_conv(r, "output", ch, kOutputs, 1);
  if (!r.at_end()) r.fail("text after the output layer");
  return n;
}

BeatNetwork BeatNetwork::load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot read the beat network");
  std::ostringstream s;
  s << in.rdbuf();
  return parse(s.str(), path);
}

int BeatNetwork::receptive_frames() const {
  int r = (input_.taps - 1) * input_.dilation;
  for (const Conv& c : dilated_) r += (c.taps - 1) * c.dilation;
  return causal_ ? r : r / 2;
}

std::vector<float> beat_activations(const BeatNetwork& net, const float* spec, int frames) {
  const int B = net.bands(), T = frames;
  std::vector<float> out(static_cast<size_t>(std::max(0, T)) * BeatNetwork::kOutputs);
  if (T <= 0) return out;
  // The input: the bands and their rise over the frame before (zero before the first), column per frame.
  Eigen::MatrixXf x(2 * B, T);
  for (int t = 0; t < T; ++t)
    for (int b = 0; b < B; ++b) {
      const float v = spec[static_cast<size_t>(t) * B + b], p = t ? spec[static_cast<size_t>(t - 1) * B + b] : 0.0f;
      x(b, t) = v;
      x(B + b, t) = std::max(0.0f, v - p);
    }
  // One layer over every frame: the taps read zeros before the first frame and after the last.
  auto conv = [&](const BeatNetwork::Conv& c, const Eigen::MatrixXf& in) {
    Eigen::MatrixXf y = NetworkMapV(c.bias.data(), c.out).replicate(1, T);
    for (int k = 0; k < c.taps; ++k) {
      const int off = net.tap_offset(k, c.taps, c.dilation);
      const int t0 = std::max(0, -off), t1 = std::min(T, T - off);
      if (t1 <= t0) continue;
      const NetworkMapW w(c.weight.data() + static_cast<size_t>(k) * c.out * c.in, c.out, c.in);
      y.middleCols(t0, t1 - t0).noalias() += w * in.middleCols(t0 + off, t1 - t0);
    }
    return y;
  };
  Eigen::MatrixXf h = conv(net.input_layer(), x).unaryExpr(&network_elu);
  for (size_t l = 0; l < net.dilated().size(); ++l) {
    const Eigen::MatrixXf u = conv(net.dilated()[l], h).unaryExpr(&network_elu);
    h += conv(net.mixing()[l], u);
  }
  const Eigen::MatrixXf z = conv(net.output_layer(), h);
  for (int t = 0; t < T; ++t) network_softmax3(z.col(t).data(), &out[static_cast<size_t>(t) * 3]);
  return out;
}

BeatNetworkStream::BeatNetworkStream(const BeatNetwork& net) : net_(net) {
  if (!net.causal()) throw InputError("a non-causal beat network cannot run frame by frame");
  const int B = net.bands(), C = net.channels();
  prev_bands_.assign(static_cast<size_t>(B), 0.0f);
  auto ring = [](int reach, int width) {
    Ring r;
    r.frames = reach + 1;
    r.data.assign(static_cast<size_t>(r.frames) * static_cast<size_t>(width), 0.0f);
    return r;
  };
  const BeatNetwork::Conv& in = net.input_layer();
  rings_.push_back(ring((in.taps - 1) * in.dilation, 2 * B));
  for (const BeatNetwork::Conv& c : net.dilated()) rings_.push_back(ring((c.taps - 1) * c.dilation, C));
  x_.assign(static_cast<size_t>(2 * B), 0.0f);
  h_.assign(static_cast<size_t>(C), 0.0f);
  u_.assign(static_cast<size_t>(C), 0.0f);
  logits_.assign(BeatNetwork::kOutputs, 0.0f);
}

void BeatNetworkStream::reset() {
  std::fill(prev_bands_.begin(), prev_bands_.end(), 0.0f);
  for (Ring& r : rings_) std::fill(r.data.begin(), r.data.end(), 0.0f), r.at = 0;
}

void BeatNetworkStream::process(const float* bands, float out[BeatNetwork::kOutputs]) {
  using MapOut = Eigen::Map<Eigen::VectorXf>;
  const int B = net_.bands(), C = net_.channels();
  // One layer at the newest frame: `in` joins the layer's ring, the taps read back along it.
  auto step = [&](const BeatNetwork::Conv& c, Ring& r, const float* in, float* y) {
    const auto width = static_cast<size_t>(c.in);
    std::copy(in, in + width, r.data.begin() + static_cast<long>(static_cast<size_t>(r.at) * width));
    MapOut yv(y, c.out);
    yv = NetworkMapV(c.bias.data(), c.out);
    for (int k = 0; k < c.taps; ++k) {
      const int slot = ((r.at + net_.tap_offset(k, c.taps, c.dilation)) % r.frames + r.frames) % r.frames;
      const NetworkMapW w(c.weight.data() + static_cast<size_t>(k) * c.out * c.in, c.out, c.in);
      yv.noalias() += w * NetworkMapV(r.data.data() + static_cast<size_t>(slot) * width, c.in);
    }
    r.at = (r.at + 1) % r.frames;
  };
  for (int b = 0; b < B; ++b) {
    x_[static_cast<size_t>(b)] = bands[b];
    x_[static_cast<size_t>(B + b)] = std::max(0.0f, bands[b] - prev_bands_[static_cast<size_t>(b)]);
    prev_bands_[static_cast<size_t>(b)] = bands[b];
  }
  step(net_.input_layer(), rings_[0], x_.data(), h_.data());
  for (float& v : h_) v = network_elu(v);
  for (size_t l = 0; l < net_.dilated().size(); ++l) {
    step(net_.dilated()[l], rings_[l + 1], h_.data(), u_.data());
    for (float& v : u_) v = network_elu(v);
    const BeatNetwork::Conv& m = net_.mixing()[l];
    MapOut hv(h_.data(), C);
    hv.noalias() += NetworkMapW(m.weight.data(), m.out, m.in) * NetworkMapV(u_.data(), C);  // two statements: a sum with a product would need a temporary
    hv += NetworkMapV(m.bias.data(), C);
  }
  const BeatNetwork::Conv& o = net_.output_layer();
  MapOut lv(logits_.data(), o.out);
  lv = NetworkMapV(o.bias.data(), o.out);
  lv.noalias() += NetworkMapW(o.weight.data(), o.out, o.in) * NetworkMapV(h_.data(), C);
  network_softmax3(logits_.data(), out);
}

}  // namespace d2m
