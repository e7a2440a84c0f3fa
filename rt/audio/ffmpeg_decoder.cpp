#include "ffmpeg_decoder.hpp"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/mem.h>
#include <libavutil/opt.h>
#include <libswresample/swresample.h>
}

#include <algorithm>
#include <cstring>

#include "rt/core/error.hpp"

namespace d2m {

namespace {
std::string av_error(int e) {
  char b[AV_ERROR_MAX_STRING_SIZE] = {};
  av_strerror(e, b, sizeof b);
  return b;
}
}  // namespace

FfmpegDecoder::FfmpegDecoder(const std::string& path) : path_(path) {
  av_log_set_level(AV_LOG_QUIET);  // its messages would repeat ours
  // FFmpeg zeroes what a header's chunk sizes ask for before reading them: an 82-byte WAV whose LIST chunk
  // claims 4 GB took 1.9 GB and 5 s inside avformat_open_input. Decoding audio never needs a single
  // block near 64 MB (a second of 64-channel float audio at 192 kHz is 49 MB), so larger requests fail.
  av_max_alloc(64u << 20);
  int e = avformat_open_input(&fmt_, path.c_str(), nullptr, nullptr);
  if (e < 0) throw NotAudioError(path + ": not a readable audio file (" + av_error(e) + ")");
  auto fail = [&](const std::string& why, bool not_audio) {
    release();
    if (not_audio) throw NotAudioError(path + ": " + why);
    throw InputError(path + ": " + why);
  };
  if ((e = avformat_find_stream_info(fmt_, nullptr)) < 0) fail("not a readable audio file (" + av_error(e) + ")", true);
  const AVCodec* dec = nullptr;
  stream_ = av_find_best_stream(fmt_, AVMEDIA_TYPE_AUDIO, -1, -1, &dec, 0);
  if (stream_ < 0 || !dec) fail("no audio stream in it", true);
  const AVStream* st = fmt_->streams[stream_];
  codec_ = avcodec_alloc_context3(dec);
  if (!codec_ || avcodec_parameters_to_context(codec_, st->codecpar) < 0 || avcodec_open2(codec_, dec, nullptr) < 0)
    fail(std::string("cannot decode its ") + dec->name + " audio", false);
  rate_ = codec_->sample_rate;
  channels_ = codec_->ch_layout.nb_channels;
  if (rate_ <= 0 || channels_ <= 0) fail("its audio stream has no sample rate or channels", false);
  const double seconds = st->duration != AV_NOPTS_VALUE ? st->duration * av_q2d(st->time_base)
                         : fmt_->duration != AV_NOPTS_VALUE ? fmt_->duration / static_cast<double>(AV_TIME_BASE)
                                                            : 0.0;
  frames_ = static_cast<long long>(seconds * rate_ + 0.5);
  format_ = std::string(fmt_->iformat->name) + "/" + dec->name;
  if (swr_alloc_set_opts2(&swr_, &codec_->ch_layout, AV_SAMPLE_FMT_FLT, rate_, &codec_->ch_layout, codec_->sample_fmt, rate_, 0, nullptr) < 0 ||
      swr_init(swr_) < 0)
    fail("cannot convert its samples", false);
  in_format_ = codec_->sample_fmt;
  packet_ = av_packet_alloc();
  frame_ = av_frame_alloc();
}

FfmpegDecoder::~FfmpegDecoder() { release(); }

void FfmpegDecoder::release() {
  av_free(pending_), pending_ = nullptr;
  av_frame_free(&frame_);
  av_packet_free(&packet_);
  swr_free(&swr_);
  avcodec_free_context(&codec_);
  avformat_close_input(&fmt_);
}

bool FfmpegDecoder::decode_more() {
  for (;;) {
    const int r = avcodec_receive_frame(codec_, frame_);
    if (r == 0) {
      // The converter was set up for the stream's first format; a damaged stream can change it mid-way,
      // and converting such a frame read planes that were not there (a crash found by the audio fuzzer).
      if (frame_->format != in_format_ || frame_->ch_layout.nb_channels != channels_ || frame_->sample_rate != rate_) {
        av_frame_unref(frame_);
        throw InputError(path_ + ": damaged audio (its format changes mid-stream)");
      }
      const int out_cap = swr_get_out_samples(swr_, frame_->nb_samples);
      const size_t need = static_cast<size_t>(std::max(out_cap, 0)) * static_cast<size_t>(channels_);
      if (need > pending_cap_) {
        av_free(pending_);
        pending_ = static_cast<float*>(av_malloc(need * sizeof(float)));
        if (!pending_) throw std::bad_alloc();
        pending_cap_ = need;
      }
      auto* out = reinterpret_cast<uint8_t*>(pending_);
      const int got = swr_convert(swr_, &out, out_cap, const_cast<const uint8_t**>(frame_->extended_data), frame_->nb_samples);
      av_frame_unref(frame_);
      if (got < 0) throw InputError(path_ + ": cannot convert its samples (" + av_error(got) + ")");
      pending_frames_ = static_cast<size_t>(got), pending_at_ = 0;
      if (got > 0) return true;
      continue;
    }
    if (r == AVERROR_EOF) return false;
    if (r != AVERROR(EAGAIN)) throw InputError(path_ + ": damaged audio (" + av_error(r) + ")");
    if (flushing_) return false;
    // The decoder wants more: the next packet of our stream, or the end.
    int e = 0;
    while ((e = av_read_frame(fmt_, packet_)) >= 0 && packet_->stream_index != stream_) av_packet_unref(packet_);
    if (e < 0) {
      flushing_ = true;
      avcodec_send_packet(codec_, nullptr);
      continue;
    }
    e = avcodec_send_packet(codec_, packet_);
    av_packet_unref(packet_);
    // A damaged packet is skipped, as players do; what is lost shows in the frame count at the end.
    if (e < 0 && e != AVERROR(EAGAIN) && e != AVERROR_INVALIDDATA) throw InputError(path_ + ": damaged audio (" + av_error(e) + ")");
  }
}

size_t FfmpegDecoder::read(float* interleaved, size_t max_frames) {
  size_t done = 0;
  while (done < max_frames) {
    if (pending_at_ == pending_frames_) {
      if (done_ || !decode_more()) {
        done_ = true;
        break;
      }
    }
    const size_t n = std::min(max_frames - done, pending_frames_ - pending_at_);
    std::memcpy(interleaved + done * static_cast<size_t>(channels_), pending_ + pending_at_ * static_cast<size_t>(channels_),
                n * static_cast<size_t>(channels_) * sizeof(float));
    pending_at_ += n, done += n;
  }
  return done;
}

}  // namespace d2m
