#include "audio_player.hpp"

#include <portaudio.h>

#include <algorithm>

#include "audio_file.hpp"
#include "library_messages.hpp"
#include "rt/core/error.hpp"

namespace d2m {

AudioPlayer::AudioPlayer(const std::string& path, double max_seconds) {
  {
    AudioFileReader probe(path, 48000.0);  // a clear error for a file that does not open, before any device
    if (probe.duration_s() > max_seconds) throw InputError(path + ": too long to play (" + std::to_string(static_cast<long>(probe.duration_s())) + " s)");
  }
  route_audio_library_messages();
  if (Pa_Initialize() != paNoError) throw InputError("PortAudio cannot start: no audio output");
  pa_ = true;
  const PaDeviceIndex dev = Pa_GetDefaultOutputDevice();
  if (dev == paNoDevice) {
    Pa_Terminate();
    pa_ = false;
    throw InputError("no audio output device");
  }
  const PaDeviceInfo* info = Pa_GetDeviceInfo(dev);
  rate_ = info->defaultSampleRate > 0 ? info->defaultSampleRate : 48000.0;
  const PaHostApiInfo* api = Pa_GetHostApiInfo(info->hostApi);
  output_ = std::string(info->name) + " (" + (api ? api->name : "unknown host API") + ")";
  samples_ = read_audio_mono(path, rate_);
  PaStreamParameters out{};
  out.device = dev;
  out.channelCount = 1;
  out.sampleFormat = paFloat32;
  out.suggestedLatency = info->defaultLowOutputLatency;
  PaStream* s = nullptr;
  const PaError e = Pa_OpenStream(
      &s, nullptr, &out, rate_, 256, paNoFlag,
      [](const void* i, void* o, unsigned long f, const PaStreamCallbackTimeInfo* t, PaStreamCallbackFlags fl, void* a) {
        return AudioPlayer::on_audio(i, o, f, t, fl, a);
      },
      this);
  if (e != paNoError) {
    Pa_Terminate();
    pa_ = false;
    throw InputError(std::string("cannot open the audio output: ") + Pa_GetErrorText(e));
  }
  stream_ = s;
}

AudioPlayer::~AudioPlayer() {
  if (stream_) {
    Pa_StopStream(static_cast<PaStream*>(stream_));
    Pa_CloseStream(static_cast<PaStream*>(stream_));
  }
  if (pa_) Pa_Terminate();
}

void AudioPlayer::start() {
  if (Pa_StartStream(static_cast<PaStream*>(stream_)) != paNoError) throw InputError("cannot start the audio output");
}

void AudioPlayer::seek(double t) {
  const double c = std::clamp(t, 0.0, duration_s());
  pos_ = static_cast<size_t>(c * rate_);
}

int AudioPlayer::on_audio(const void*, void* out, unsigned long frames, const void*, unsigned long, void* arg) {
  auto* self = static_cast<AudioPlayer*>(arg);
  auto* o = static_cast<float*>(out);
  if (self->paused_.load(std::memory_order_relaxed)) {
    std::fill(o, o + frames, 0.0f);
    return paContinue;
  }
  size_t pos = self->pos_.load(std::memory_order_relaxed);
  const size_t n = self->samples_.size();
  for (unsigned long i = 0; i < frames; ++i) o[i] = pos < n ? self->samples_[pos++] : 0.0f;
  self->pos_.store(pos, std::memory_order_relaxed);
  return paContinue;
}

}  // namespace d2m
