#include "rhythm_model.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>

#include <Eigen/Dense>

#include "rt/core/error.hpp"

namespace d2m {

namespace {
#include "rhythm_model_builtin.inc"  // const char kBuiltinRhythmModel[]
}  // namespace

RhythmModel::RhythmModel(int cells, int components, std::vector<Meter> meters, std::vector<Component> parameters)
    : cells_(cells), components_(components), meters_(std::move(meters)), params_(std::move(parameters)) {
  kinds_ = static_cast<int>(params_.size()) / (cells_ * components_);
  prepare();
}

namespace {
using Mat = Eigen::Matrix<double, RhythmModel::kDim, RhythmModel::kDim>;
Mat full(const float* tri) {
  Mat m;
  int k = 0;
  for (int i = 0; i < RhythmModel::kDim; ++i)
    for (int j = i; j < RhythmModel::kDim; ++j) m(i, j) = m(j, i) = tri[k++];
  return m;
}
}  // namespace

void RhythmModel::set_beat_change(std::vector<float> shares) {
  if (!shares.empty() && shares.size() != static_cast<size_t>((kinds_ + 1) * kChangeBins))
    throw InputError("rhythm model: beat-change needs " + std::to_string(kChangeBins) + " shares per kind and for the background");
  beat_change_ = std::move(shares);
  change_llr_.assign(beat_change_.empty() ? 0 : static_cast<size_t>(kinds_ * kChangeBins), 0.0f);
  const float* bg = beat_change_.data() + static_cast<size_t>(kinds_ * kChangeBins);
  for (size_t i = 0; i < change_llr_.size(); ++i) change_llr_[i] = std::log(beat_change_[i] / bg[i % kChangeBins]);
}

bool RhythmModel::positive_definite(const float* cov) {
  Eigen::LLT<Mat> llt(full(cov));
  return llt.info() == Eigen::Success && llt.matrixL().toDenseMatrix().diagonal().minCoeff() > 1e-6;
}

void RhythmModel::prepare() {
  // Per component, in rows of kSoaRows numbers over the classes (see log_likelihoods): its mean, its
  // log weight - log|2 pi C| / 2, and its inverse covariance's upper triangle, off-diagonal terms doubled.
  const auto n_classes = static_cast<size_t>(classes()), g_count = static_cast<size_t>(components_);
  soa_.assign(g_count * kSoaRows * n_classes, 0.0f);
  for (size_t k = 0; k < n_classes; ++k)
    for (size_t g = 0; g < g_count; ++g) {
      const Component& c = params_[k * g_count + g];
      const Mat cov = full(c.cov);
      const Mat inv = cov.inverse();
      float* p = &soa_[g * kSoaRows * n_classes + k];
      int row = 0;
      const auto put = [&](float v) { p[static_cast<size_t>(row++) * n_classes] = v; };
      for (int r = 0; r < kDim; ++r) put(c.mean[r]);
      put(static_cast<float>(std::log(std::max(1e-12f, c.weight)) - 0.5 * kDim * std::log(2 * std::numbers::pi) - 0.5 * std::log(cov.determinant())));
      for (int r = 0; r < kDim; ++r)
        for (int q = r; q < kDim; ++q) put((r == q ? 1.0f : 2.0f) * static_cast<float>(inv(r, q)));
    }
}

namespace {
// e^x for x <= 0 (larger x are not asked for), within 2e-7 of std::exp, in operations the compiler can
// vectorise: x = n ln 2 + r with |r| <= ln 2 / 2, e^r by its Taylor series to r^6, 2^n in the exponent bits.
inline float exp_nonpositive(float x) {
  x = x < -87.0f ? -87.0f : x;  // 2^n stays a normal number; the terms this small do not count
  // n = x / ln 2 rounded to the nearest integer by adding 1.5 * 2^23, which also leaves n in the low bits
  // (read there rather than converted: defined for every input, a NaN included).
  const float v = x * 1.44269504f + 12582912.0f;
  const float n = v - 12582912.0f;
  const std::uint32_t n_bits = std::bit_cast<std::uint32_t>(v) - 0x4B400000u;
  const float r = (x - n * 0.693145752f) - n * 1.42860677e-6f;  // ln 2 in two parts: n * hi is exact
  float p = 1.0f / 720;
  p = p * r + 1.0f / 120;
  p = p * r + 1.0f / 24;
  p = p * r + 1.0f / 6;
  p = p * r + 0.5f;
  p = p * r + 1.0f;
  p = p * r + 1.0f;
  return p * std::bit_cast<float>((n_bits + 127u) << 23);
}
}  // namespace

void RhythmModel::log_likelihoods(const FluxFrame& f, float* out) const {
  // A chunk of classes at a time, each step over the chunk (one component's parameters for consecutive
  // classes lie side by side), so that the loops run on vectors of classes; on the stack, since one model
  // serves several threads at once.
  static_assert(kDim == 3, "the loop below spells out a 3-feature quadratic form");
  constexpr int kChunk = 64;
  const int n_classes = classes();
  const auto stride = static_cast<size_t>(n_classes);
  for (int k0 = 0; k0 < n_classes; k0 += kChunk) {
    const int n = std::min(kChunk, n_classes - k0);
    float term[16][kChunk], best[kChunk], sum[kChunk];
    for (int i = 0; i < n; ++i) best[i] = -std::numeric_limits<float>::infinity();
    for (int g = 0; g < components_; ++g) {
      const float* p = &soa_[static_cast<size_t>(g) * kSoaRows * stride + static_cast<size_t>(k0)];
      const auto row = [&](int r) { return p + static_cast<size_t>(r) * stride; };
      const float *m0 = row(0), *m1 = row(1), *m2 = row(2), *ln = row(3);
      const float *i00 = row(4), *i01 = row(5), *i02 = row(6), *i11 = row(7), *i12 = row(8), *i22 = row(9);
      float* t = term[g];
      for (int i = 0; i < n; ++i) {
        const float d0 = f[0] - m0[i], d1 = f[1] - m1[i], d2 = f[2] - m2[i];
        float q = 0;
        q += i00[i] * d0 * d0;
        q += i01[i] * d0 * d1;
        q += i02[i] * d0 * d2;
        q += i11[i] * d1 * d1;
        q += i12[i] * d1 * d2;
        q += i22[i] * d2 * d2;
        t[i] = ln[i] - 0.5f * q;
        best[i] = best[i] < t[i] ? t[i] : best[i];
      }
    }
    for (int i = 0; i < n; ++i) sum[i] = 0;
    for (int g = 0; g < components_; ++g)
      for (int i = 0; i < n; ++i) sum[i] += exp_nonpositive(term[g][i] - best[i]);
    for (int i = 0; i < n; ++i) out[k0 + i] = best[i] + std::log(sum[i]);
  }
}

std::string RhythmModel::to_text() const {
  std::ostringstream o;
  o.precision(6);
  o << "d2m-rhythm-model 2\ncells " << cells_ << " components " << components_ << " kinds " << kinds_ << "\n";
  o << "offset " << offset_s_ << "\n";
  for (const Meter& m : meters_) {
    o << "meter " << m.beats << " kinds";
    for (int k : m.kinds) o << ' ' << k;
    o << '\n';
  }
  for (const Component& c : params_) {
    o << c.weight;
    for (float v : c.mean) o << ' ' << v;
    for (float v : c.cov) o << ' ' << v;
    o << '\n';
  }
  if (has_beat_change()) {
    o << "beat-change " << kChangeBins;
    for (float v : beat_change_) o << ' ' << v;
    o << '\n';
  }
  return o.str();
}

RhythmModel RhythmModel::parse(const std::string& text, const std::string& where) {
  std::istringstream in(text);
  std::string line, word;
  int line_no = 0;
  auto fail = [&](const std::string& what) { throw InputError(where + ":" + std::to_string(line_no) + ": " + what); };
  ++line_no;
  if (!std::getline(in, line) || line != "d2m-rhythm-model 2") fail("not a d2m rhythm model (expected 'd2m-rhythm-model 2')");
  ++line_no;
  int cells = 0, components = 0, kinds = 0;
  {
    if (!std::getline(in, line)) fail("missing 'cells N components G kinds K'");
    std::istringstream h(line);
    std::string a, b, c;
    if (!(h >> a >> cells >> b >> components >> c >> kinds) || a != "cells" || b != "components" || c != "kinds")
      fail("expected 'cells N components G kinds K'");
    if (cells < 2 || cells > 64 || components < 1 || components > 16 || kinds < 1 || kinds > 32)
      fail("cells must be 2-64, components 1-16 and kinds 1-32");
  }
  double offset = 0;
  if (in.peek() == 'o') {
    ++line_no;
    std::getline(in, line);
    std::istringstream l(line);
    std::string a;
    if (!(l >> a >> offset) || a != "offset" || !std::isfinite(offset) || std::abs(offset) > 0.2) fail("expected 'offset S' with |S| <= 0.2 s");
  }
  std::vector<Meter> meters;
  while (in.peek() == 'm') {
    ++line_no;
    std::getline(in, line);
    std::istringstream l(line);
    std::string a, b;
    Meter m{0, {}};
    if (!(l >> a >> m.beats >> b) || a != "meter" || b != "kinds" || m.beats < 1 || m.beats > 12) fail("expected 'meter N kinds K1 .. KN' with N 1-12");
    int k;
    while (l >> k) {
      if (k < 0 || k >= kinds) fail("a meter names a kind the model does not have");
      m.kinds.push_back(k);
    }
    if (static_cast<int>(m.kinds.size()) != m.beats) fail("a meter of N beats needs N kinds");
    if (meters.size() >= 8) fail("more than 8 meters");
    meters.push_back(std::move(m));
  }
  if (meters.empty()) fail("no meter");
  std::vector<Component> p;
  const size_t want = static_cast<size_t>(kinds * cells * components);
  while (p.size() < want && std::getline(in, line)) {
    ++line_no;
    std::istringstream l(line);
    Component c{};
    bool ok = static_cast<bool>(l >> c.weight) && std::isfinite(c.weight);
    for (float& v : c.mean) ok = ok && (l >> v) && std::isfinite(v);
    for (float& v : c.cov) ok = ok && (l >> v) && std::isfinite(v);
    if (!ok) fail("expected " + std::to_string(1 + kDim + kCov) + " finite numbers: weight, mean, covariance");
    if (c.weight < 0 || c.weight > 1) fail("a weight is outside 0-1");
    if (!positive_definite(c.cov)) fail("a covariance is not positive definite");
    p.push_back(c);
  }
  if (p.size() < want) fail("the file ends after " + std::to_string(p.size()) + " of " + std::to_string(want) + " components");
  std::vector<float> change;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    std::istringstream l(line);
    std::string a;
    int bins = 0;
    if (!(l >> a >> bins) || a != "beat-change" || !change.empty() || bins != kChangeBins)
      fail("expected at most one 'beat-change " + std::to_string(kChangeBins) + " SHARES...' line after the components");
    float v;
    while (l >> v) {
      if (!(v > 0.0f) || !(v <= 1.0f)) fail("a beat-change share is outside (0, 1]");
      change.push_back(v);
    }
    if (change.size() != static_cast<size_t>((kinds + 1) * kChangeBins))
      fail("beat-change needs " + std::to_string(kChangeBins) + " shares per kind and for the background");
  }
  RhythmModel m(cells, components, std::move(meters), std::move(p));
  m.set_offset_s(offset);
  if (!change.empty()) m.set_beat_change(std::move(change));
  return m;
}

RhythmModel RhythmModel::load(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path + ": cannot open");
  std::string text;
  char buf[4096];
  while (f.read(buf, sizeof buf) || f.gcount() > 0) {
    text.append(buf, static_cast<size_t>(f.gcount()));
    if (text.size() > (1u << 20)) throw InputError(path + ": larger than any rhythm model (1 MiB)");
  }
  return parse(text, path);
}

const RhythmModel& RhythmModel::builtin() {
  static const RhythmModel m = parse(kBuiltinRhythmModel, "builtin rhythm model");
  return m;
}

}  // namespace d2m
