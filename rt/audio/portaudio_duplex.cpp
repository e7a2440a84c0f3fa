#include "portaudio_duplex.hpp"

#include <portaudio.h>

#include <algorithm>
#include <cmath>

#include "library_messages.hpp"
#include "portaudio_devices.hpp"
#include "rt/core/error.hpp"

namespace d2m {

PortAudioDuplex::PortAudioDuplex(const std::string& device, double rate, int period) : period_(period) {
  route_audio_library_messages();
  const PaError e = Pa_Initialize();
  if (e != paNoError) throw InputError(std::string("PortAudio cannot start: ") + Pa_GetErrorText(e));
  try {
    const int idx = find_audio_device(device, true, true);
    const PaDeviceInfo* d = Pa_GetDeviceInfo(idx);
    if (d->maxInputChannels < 1 || d->maxOutputChannels < 1)
      throw InputError(std::string("audio device \"") + d->name + "\" cannot both play and capture: a latency measurement needs both");
    name_ = d->name;
    rate_ = rate > 0 ? rate : d->defaultSampleRate;
    PaStreamParameters in{}, out{};
    in.device = out.device = idx;
    in.channelCount = out.channelCount = 1;
    in.sampleFormat = out.sampleFormat = paFloat32 | paNonInterleaved;
    in.suggestedLatency = d->defaultLowInputLatency;
    out.suggestedLatency = d->defaultLowOutputLatency;
    PaStream* s = nullptr;
    const PaError oe = Pa_OpenStream(&s, &in, &out, rate_, static_cast<unsigned long>(period), paClipOff,
                                     [](const void* i, void* o, unsigned long f, const PaStreamCallbackTimeInfo* t, PaStreamCallbackFlags fl, void* a) {
                                       return PortAudioDuplex::on_audio(i, o, f, t, fl, a);
                                     },
                                     this);
    if (oe != paNoError) throw InputError("cannot open audio device \"" + name_ + "\" to play and capture: " + Pa_GetErrorText(oe));
    stream_ = s;
    if (const PaStreamInfo* si = Pa_GetStreamInfo(s)) {
      rate_ = si->sampleRate;
      capture_ = static_cast<int>(std::lround(si->inputLatency * rate_));
      playback_ = static_cast<int>(std::lround(si->outputLatency * rate_));
    }
  } catch (...) {
    Pa_Terminate();
    throw;
  }
}

PortAudioDuplex::~PortAudioDuplex() {
  stop();
  if (stream_) Pa_CloseStream(static_cast<PaStream*>(stream_));
  Pa_Terminate();
}

void PortAudioDuplex::start(DuplexCallback cb) {
  callback_ = std::move(cb);
  const PaError e = Pa_StartStream(static_cast<PaStream*>(stream_));
  if (e != paNoError) throw InputError("cannot start audio device \"" + name_ + "\": " + Pa_GetErrorText(e));
}

void PortAudioDuplex::stop() {
  if (stream_ && Pa_IsStreamActive(static_cast<PaStream*>(stream_)) == 1) Pa_StopStream(static_cast<PaStream*>(stream_));
}

bool PortAudioDuplex::alive() const { return stream_ && Pa_IsStreamActive(static_cast<PaStream*>(stream_)) == 1; }

int PortAudioDuplex::on_audio(const void* in, void* out, unsigned long frames, const void*, unsigned long flags, void* arg) {
  auto* self = static_cast<PortAudioDuplex*>(arg);
  if (flags & (paInputOverflow | paInputUnderflow | paOutputOverflow | paOutputUnderflow)) self->xruns_.fetch_add(1, std::memory_order_relaxed);
  const float* i = in ? static_cast<const float* const*>(in)[0] : nullptr;
  float* o = static_cast<float* const*>(out)[0];
  if (i && self->callback_) self->callback_(i, o, static_cast<int>(frames));
  else std::fill(o, o + frames, 0.0f);
  return paContinue;
}

}  // namespace d2m
