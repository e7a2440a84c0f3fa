#include "portaudio_source.hpp"

#include <portaudio.h>

#include "library_messages.hpp"
#include "rt/core/error.hpp"

namespace d2m {

PortAudioSource::PortAudioSource(const std::string& device, double rate, int period) : rate_(rate), period_(period) {
  route_audio_library_messages();
  const PaError e = Pa_Initialize();
  if (e != paNoError) throw InputError(std::string("PortAudio cannot start: ") + Pa_GetErrorText(e));
  try {
    const int idx = find_audio_device(device, true, false);
    const PaDeviceInfo* d = Pa_GetDeviceInfo(idx);
    if (d->maxInputChannels < 1) throw InputError(std::string("audio device \"") + d->name + "\" has no inputs");
    name_ = d->name;
    channels_ = d->maxInputChannels >= 2 ? 2 : 1;
    PaStreamParameters in{};
    in.device = idx;
    in.channelCount = channels_;
    in.sampleFormat = paFloat32 | paNonInterleaved;
    in.suggestedLatency = d->defaultLowInputLatency;
    PaStream* s = nullptr;
    const PaError oe = Pa_OpenStream(&s, &in, nullptr, rate, static_cast<unsigned long>(period), paNoFlag, 
                                     [](const void* i, void* o, unsigned long f, const PaStreamCallbackTimeInfo* t, PaStreamCallbackFlags fl, void* a) {
                                       return PortAudioSource::on_audio(i, o, f, t, fl, a);
                                     },
                                     this);
    if (oe != paNoError) throw InputError("cannot open audio device \"" + name_ + "\": " + Pa_GetErrorText(oe));
    stream_ = s;
  } catch (...) {
    Pa_Terminate();
    throw;
  }
}

PortAudioSource::~PortAudioSource() {
  stop();
  if (stream_) Pa_CloseStream(static_cast<PaStream*>(stream_));
  Pa_Terminate();
}

void PortAudioSource::start(AudioCallback cb) {
  callback_ = std::move(cb);
  const PaError e = Pa_StartStream(static_cast<PaStream*>(stream_));
  if (e != paNoError) throw InputError("cannot start audio device \"" + name_ + "\": " + Pa_GetErrorText(e));
}

void PortAudioSource::stop() {
  if (stream_ && Pa_IsStreamActive(static_cast<PaStream*>(stream_)) == 1) Pa_StopStream(static_cast<PaStream*>(stream_));
}

bool PortAudioSource::alive() const { return stream_ && Pa_IsStreamActive(static_cast<PaStream*>(stream_)) == 1; }

int PortAudioSource::on_audio(const void* in, void*, unsigned long frames, const void*, unsigned long flags, void* arg) {
  auto* self = static_cast<PortAudioSource*>(arg);
  if (flags & (paInputOverflow | paInputUnderflow)) self->xruns_.fetch_add(1);
  if (in && self->callback_) self->callback_(static_cast<const float* const*>(in), self->channels_, static_cast<int>(frames), 0);
  return paContinue;
}

}  // namespace d2m
