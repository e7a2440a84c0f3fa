// d2m live: the real-time engine on a JACK port, a PortAudio device or a file; d2m play --jack: a JACK
// player for tests and rehearsals; d2m devices: the audio devices PortAudio sees.
#include <algorithm>
#include <chrono>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <thread>

#include "commands.hpp"
#include "stage_commands.hpp"
#include "tempo_range.hpp"
#include "offline/motion/motion_library.hpp"
#include "rt/core/error.hpp"
#include "rt/core/memory_lock.hpp"
#include "rt/audio/file_source.hpp"
#include "rt/audio/jack_source.hpp"
#include "rt/live/live_engine.hpp"
#include "rt/audio/library_messages.hpp"
#include "rt/core/raw_clock.hpp"
#include "rt/live/link_source.hpp"
#include "rt/live/midi_clock_source.hpp"
#include "rt/live/osc_input.hpp"
#include "rt/live/tap_source.hpp"
#include "rt/output/link_output.hpp"
#include "rt/output/osc_output.hpp"
#include "rt/audio/portaudio_source.hpp"
#include "viewer/pose_feed.hpp"
#include "viewer/viewer_window.hpp"

namespace d2m::cli {
namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

void sleep_ms(int ms) { std::this_thread::sleep_for(std::chrono::milliseconds(ms)); }

// The HUD's font is ASCII.
std::string ascii(std::string s) {
  for (const auto& [from, to] : {std::pair<std::string, std::string>{"·", "-"}, {"→", "->"}})
    for (size_t at; (at = s.find(from)) != std::string::npos;) s.replace(at, from.size(), to);
  return s;
}

}  // namespace

void add_live(CLI::App& app) {
  auto* cmd = app.add_subcommand("live", stage_about("live"));
  static bool jack = false, freewheel = false, headless = false, quiet = false;
  static std::string connect, device, file, motions, events, record, client = "d2m-live";
  static std::optional<double> fps;
  static double output_latency_ms = 0, duration = 0, rate = 48000;
  static int period = 256;
  static std::uint32_t seed = 1;
  cmd->add_flag("--jack", jack, "Listen on a JACK input port (the server must be running)");
  cmd->add_option("--connect", connect, "With --jack: connect the input to this port (\"system\" for the first capture port)");
  cmd->add_option("--client-name", client, "With --jack: the JACK client name")->capture_default_str();
  cmd->add_option("--device", device, "Listen on a PortAudio input device: index, name (or part) or \"default\"");
  cmd->add_option("--file", file, "Play this song file to the engine in real time")->check(CLI::ExistingFile);
  cmd->add_flag("--freewheel", freewheel, "With --file: as fast as the CPU allows (tests, benchmarks)");
  static std::optional<std::string> play_jack;
  cmd->add_option("--play-jack", play_jack, "With --file: play the song into JACK (connected to PORT, or \"system\") and dance to it on JACK's clock")
      ->expected(0, 1)
      ->default_str("");
  cmd->add_option("--rate", rate, "With --file or --device: the sample rate")->check(finite_range(8000, 384000))->capture_default_str();
  cmd->add_option("--period", period, "With --file or --device: frames per period")->check(CLI::Range(16, 4096))->capture_default_str();
  cmd->add_option("--motions", motions, "Motion library: a .d2mdb file, a folder of BVH clips, or builtin (the procedural dancer); default: the CMU salsa capture shipped with d2m");
  cmd->add_option("--fps", fps, "True frame rate of the BVH clips given with --motions")->check(finite_range(1.0, 10000.0));
  cmd->add_option("--events", events, "Log beats and keyframes shown as JSON lines");
  cmd->add_option("--record", record, "Record the 100 Hz pose stream as BVH");
  cmd->add_option("--output-latency", output_latency_ms, "Show poses this many ms early, to pay a projector's delay")
      ->check(CLI::Range(0.0, 1000.0));
  cmd->add_option("--duration", duration, "Stop after this many seconds of audio time (0: until the input ends or Ctrl-C)");
  cmd->add_option("--seed", seed, "Seed of the planner's near-equal choices")->capture_default_str();
  cmd->add_flag("--headless", headless, "No window");
  static bool view = false, fullscreen = false, no_foot_lock = false, no_memory_lock = false;
  static int monitor = 0;
  static std::string osc, vmc;
  cmd->add_option("--osc", osc, "Send beat phase, bar phase, beats, downbeats, lock, tempo, intensity and segments to HOST:PORT (OSC over UDP; addresses in docs/reference/osc.md)");
  static OscOptions osc_opt;
  static double osc_lead_ms = 0;
  cmd->add_option("--osc-lead-ms", osc_lead_ms, "Send the OSC stream this many ms early (to pay a VJ tool's own latency)")
      ->check(finite_range(0, 2000))->capture_default_str();
  cmd->add_option("--osc-prefix", osc_opt.prefix, "Address prefix of the OSC stream")->capture_default_str();
  static bool link = false;
  cmd->add_flag("--link", link, "Join the Ableton Link session: lead it with the beat followed (the bar as quantum), or, with --beat-source auto|link, "
                                "follow a session that plays");
  static std::string beat_source = "auto", midi_clock_in, osc_in;
  static int quantum = 4;
  cmd->add_option("--beat-source", beat_source,
                  "The beat the dancer follows: audio (the tracker), link (the Ableton Link session), midi-clock (--midi-clock-in), tap "
                  "(viewer keys t/d/[ ], --osc-in), or auto: a Link session (with --link) or a clock that plays, then taps, else the audio")
      ->check(CLI::IsMember({"audio", "link", "midi-clock", "tap", "auto"}))
      ->capture_default_str();
  cmd->add_option("--midi-clock-in", midi_clock_in, "Follow the MIDI clock from this JACK MIDI port (jack_lsp; \"system\" for the first capture port)");
  cmd->add_option("--osc-in", osc_in, "Take taps, nudges, downbeats and the beat source over OSC on [HOST:]PORT (/d2m/tap, /d2m/nudge MS, /d2m/downbeat, /d2m/source NAME)");
  cmd->add_option("--quantum", quantum, "Beats per bar of the Link session, the MIDI clock and taps")->check(CLI::Range(1, 16))->capture_default_str();
  cmd->add_option("--vmc", vmc, "Send the dance to a VMC receiver (VSeeFace, Warudo, VMC4B ...) at HOST[:PORT] (port 39539 by default): "
                                "the avatar's humanoid bones at 100 Hz");
  static double vmc_hip_height = 0.93;
  cmd->add_option("--vmc-hip-height", vmc_hip_height, "The avatar's hip height in metres (positions are scaled to it)")
      ->check(finite_range(0.2, 5.0))->capture_default_str();
  cmd->add_flag("--view", view, "Show the dancer (the default unless --headless)");
  cmd->add_flag("--fullscreen", fullscreen, "With the view: full screen (no HUD until h)");
  static std::string background = "default";
  cmd->add_option("--background", background, "With the view: default, black, white, green, blue or #rrggbb")->capture_default_str();
  static int dancers = 1;
  static bool unison = false;
  cmd->add_option("--dancers", dancers, "With the view: a troupe of this many in formation, every other one mirrored")->check(CLI::Range(1, 8))->capture_default_str();
  cmd->add_flag("--unison", unison, "With --dancers: none mirrored");
  static std::string avatar = "default";
  cmd->add_option("--avatar", avatar, "With the view: the character, default (the project's mannequin), sticks (the bones), or a .vrm / .glb avatar")
      ->capture_default_str();
  static std::string look = "stage", camera = "show";
  cmd->add_option("--look", look, "With the view: stage (a pool of light on a dark floor, key and rim light, contact shadows, no HUD until h) or studio")
      ->capture_default_str();
  cmd->add_option("--camera", camera, "On the stage: show (the camera drifts with the music and changes shot every 8 bars, the light pulses on heard beats) or fixed")
      ->check(CLI::IsMember({"show", "fixed"}))
      ->capture_default_str();
  cmd->add_option("--monitor", monitor, "With --fullscreen: monitor index");
  cmd->add_flag("-q,--quiet", quiet, "No status lines");
  static bool library_verbose = false;
  cmd->add_flag("--verbose", library_verbose, "Also show ALSA's and JACK's own messages");
  cmd->add_flag("--no-foot-lock", no_foot_lock, "Let planted feet slide (to compare)");
  static double min_bpm = BarPointerConfig{}.min_bpm, max_bpm = BarPointerConfig{}.max_bpm;
  add_tempo_range(cmd, min_bpm, max_bpm);
  cmd->add_flag("--no-memory-lock", no_memory_lock,
                "Leave memory unlocked (locked, no page the audio callback touches is read in while it runs; it costs resident memory, "
                "about 350 MB with the view instead of 140)");
  cmd->callback([] {
    const int sources = (jack ? 1 : 0) + (!device.empty() ? 1 : 0) + (!file.empty() ? 1 : 0);
    if (sources != 1) throw InputError("d2m live needs exactly one input: --jack, --device NAME or --file SONG");
    if (freewheel && file.empty()) throw InputError("--freewheel needs --file");
    check_tempo_range(min_bpm, max_bpm);
    // A range check alone lets NaN through (every comparison with it is false).
    if (!std::isfinite(rate) || rate < 8000 || rate > 384000) throw InputError("--rate must be a sample rate of 8000-384000 Hz");
    if (!std::isfinite(output_latency_ms) || !std::isfinite(duration)) throw InputError("--output-latency and --duration must be finite numbers");
    const MotionDatabase db = open_motion_library(motions, fps);
    BeatSourceKind mode = BeatSourceKind::Auto;
    parse_beat_source(beat_source.c_str(), mode);
    if (mode == BeatSourceKind::MidiClock && midi_clock_in.empty()) throw InputError("--beat-source midi-clock needs --midi-clock-in PORT");
    // The booth's beat sources: Link joined when asked for (as every Link app, only once enabled), the
    // clock when a port is named, taps always.
    std::shared_ptr<LinkSession> link_session;
    std::unique_ptr<LinkSource> link_src;
    if (link || mode == BeatSourceKind::Link) link_session = make_link_session();
    if (link_session && (mode == BeatSourceKind::Link || mode == BeatSourceKind::Auto)) link_src = std::make_unique<LinkSource>(link_session, quantum);
    std::unique_ptr<MidiClockSource> clock_src;
    if (!midi_clock_in.empty()) clock_src = std::make_unique<MidiClockSource>(client + "-clock", midi_clock_in, quantum);
    TapSource tap_src(quantum);
    BeatControl beat_control;
    std::unique_ptr<AudioSource> src;
    std::unique_ptr<LiveEngine> engine;
    LiveEngineConfig cfg;
    cfg.output_latency_s = output_latency_ms / 1000.0;
    cfg.freewheel = freewheel;
    cfg.events_path = events;
    cfg.record_path = record;
    cfg.record_until_s = duration;
    cfg.planner.seed = seed;
    cfg.foot_lock = !no_foot_lock;
    cfg.min_bpm = min_bpm, cfg.max_bpm = max_bpm;
    cfg.verbose = !quiet;
    set_audio_library_verbose(library_verbose);
    cfg.beat.mode = mode;
    cfg.beat.verbose = !quiet;
    cfg.beat.lead_s = 0.05 + output_latency_ms / 1000.0;
    cfg.link_source = link_src.get();
    cfg.clock_source = clock_src.get();
    cfg.tap_source = &tap_src;
    cfg.beat_control = &beat_control;
    std::unique_ptr<OscInput> osc_input;
    if (!osc_in.empty()) osc_input = std::make_unique<OscInput>(osc_in, osc_opt.prefix, tap_src, beat_control, !quiet);
    if (jack) {
      src = std::make_unique<JackSource>(client, connect);
    } else if (!device.empty()) {
      src = std::make_unique<PortAudioSource>(device, rate, period);
    } else if (play_jack) {
      if (freewheel) throw InputError("--play-jack plays in real time; it cannot --freewheel");
      src = std::make_unique<JackPlaySource>(client, file, *play_jack);
    } else {
      src = std::make_unique<FileSource>(file, rate, period, freewheel, [&engine] { engine->wait_caught_up(); });
    }
    cfg.input_rate = src->sample_rate();
    cfg.max_period = std::max(4096, src->period_frames());
    engine = std::make_unique<LiveEngine>(db, cfg);
    if (view && headless) throw InputError("--view and --headless contradict each other");
    std::unique_ptr<viewer::ViewerWindow> win;
    viewer::StageCues live_cues;  // what the stage show hears, updated before each frame
    std::vector<Pose> troupe;
    std::vector<bool> mirror(static_cast<size_t>(dancers), false);
    double since_beat = -1;
    if (!headless) {
      viewer::WindowOptions wo;
      wo.fullscreen = fullscreen;
      wo.monitor = monitor;
      wo.title = "d2m live";
      wo.look = parse_look(look);
      wo.background = parse_background(background, wo.look);
      wo.hud = !fullscreen && wo.look == viewer::Look::Studio;
      wo.character = viewer::load_avatar(avatar);
      wo.show = camera == "show";
      wo.cues = [&live_cues](double) { return live_cues; };
      win = std::make_unique<viewer::ViewerWindow>(db.skeleton, wo);  // no display: exit 2 before anything starts
    }
    std::unique_ptr<OscOutput> osc_out, vmc_out;
    osc_opt.lead_s = osc_lead_ms / 1000.0;
    osc_opt.output_latency_s = cfg.output_latency_s;
    if (!osc.empty()) osc_out = std::make_unique<OscOutput>(osc, OscOutput::Protocol::Osc, engine->poses(), db.skeleton, osc_opt);
    if (!vmc.empty()) {
      OscOptions vmc_opt;
      vmc_opt.vmc_hip_height = vmc_hip_height;
      const std::string target = vmc.find(':') == std::string::npos ? vmc + ":" + std::to_string(kVmcDefaultPort) : vmc;
      vmc_out = std::make_unique<OscOutput>(target, OscOutput::Protocol::Vmc, engine->poses(), db.skeleton, vmc_opt);
    }
    std::unique_ptr<LinkOutput> link_out;
    if (link) link_out = std::make_unique<LinkOutput>(*engine, cfg.input_rate, link_session);
    {
      OscOutput* o = osc_out.get();
      LinkOutput* l = link_out.get();
      LinkSource* ls = link_src.get();
      engine->set_listener([o, l, ls](const MusicEvent& e) {
        // Following the session, d2m publishes nothing to it.
        if (ls && e.kind == MusicEvent::Kind::Source) ls->set_following(static_cast<int>(e.value) == static_cast<int>(BeatSourceKind::Link));
        if (o) o->notify(e);
        if (l) l->notify(e);
      });
    }
    if (osc_out) osc_out->start();
    if (link_out) link_out->start();
    if (link_src) link_src->start();
    if (clock_src) clock_src->start();
    if (osc_input) osc_input->start();
    if (win)
      win->set_key_listener([&tap_src, &beat_control](char k) {
        const std::int64_t now = raw_clock_us();
        if (k == 't') tap_src.tap(now);
        else if (k == 'd') beat_control.downbeat(now);
        else if (k == '[') beat_control.nudge_ms(-10);
        else if (k == ']') beat_control.nudge_ms(10);
      });
    if (vmc_out) vmc_out->start();
    viewer::PoseFeed feed(engine->poses());
    Pose shown;
    viewer::HudInfo hud;
    hud.title = "d2m live";
    std::uint64_t beats_seen = 0;
    auto last_frame = std::chrono::steady_clock::now();
    // Whatever way this function ends, the source stops calling into the engine before the engine goes.
    struct StopSource {
      std::unique_ptr<AudioSource>& s;
      ~StopSource() {
        if (s) s->stop();
      }
    } stop_source{src};
    LiveEngine* eng = engine.get();
    const AudioCallback cb = [eng](const float* const* ch, int n, int frames, std::int64_t capture_us) { eng->audio(ch, n, frames, capture_us); };
    // Everything is allocated by now; a file read as fast as it decodes has no deadline to keep.
    const MemoryLock memory = freewheel        ? MemoryLock{false, "memory not locked: freewheeling"}
                              : no_memory_lock ? MemoryLock{false, "memory not locked (--no-memory-lock)"}
                                               : lock_process_memory();
    if (!quiet)
      std::fprintf(stderr, "d2m live: %s; %zu clips; detection latency %d samples; output latency %.0f ms; %s\n", src->describe().c_str(),
                   db.clips.size(), engine->latency_samples(), output_latency_ms, memory.detail.c_str());
    g_stop = 0;
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    engine->start();
    src->start(cb);
    std::int64_t frames_at_connect = 0;
    auto last_try = std::chrono::steady_clock::now();
    bool was_alive = true;
    int gate_said = -1;  // what the last status line said of the silence gate: 1 quiet, 0 music, -1 nothing yet
    int agree_said = -2;  // what the last status line said of the audio's agreement with the source followed
    while (!g_stop) {
      if (win) {
        // Draw at the display's pace; the engine never waits for us.
        const double t = feed.display_time();
        if (feed.pose_at(t, shown)) {
          const LiveStats st = engine->stats();
          const auto now = std::chrono::steady_clock::now();
          const double dt = std::chrono::duration<double>(now - last_frame).count();
          last_frame = now;
          hud.beat_flash = st.beats != beats_seen ? 1.0 : std::max(0.0, hud.beat_flash - dt / 0.15);
          // Heard beats only: the silence gate reports none, and the show stands still. A phrase is 8
          // bars of 4 beats, counted from the first beat heard.
          since_beat = st.beats != beats_seen ? 0.0 : since_beat < 0 ? -1.0 : since_beat + dt;
          live_cues.beat_age_s = since_beat;
          live_cues.level = st.input_quiet || since_beat < 0 || since_beat > 2.0 ? 0.0 : std::clamp((st.input_dbfs + 40.0) / 30.0, 0.0, 1.0);
          live_cues.phrase = st.beats > 0 ? static_cast<long>((st.beats - 1) / 32) : 0;
          beats_seen = st.beats;
          hud.time_s = t;
          hud.bpm = feed.newest().bpm;
          hud.locked = feed.newest().locked;
          hud.segment = feed.newest().segment;
          hud.lookahead_s = st.planned_ahead_s;
          hud.latency_ms = output_latency_ms;
          hud.xruns = src ? static_cast<long long>(src->xruns()) : -1;
          hud.input_shown = true, hud.input_dbfs = st.input_dbfs, hud.input_quiet = st.input_quiet;
          hud.beat_source = ascii(beat_status_text(engine->beat_status()));
          troupe.assign(static_cast<size_t>(dancers), shown);
          for (int i = 0; i < dancers; ++i) mirror[static_cast<size_t>(i)] = !unison && i % 2 == 1;
          const viewer::InputState in = dancers > 1 ? win->frame(troupe, mirror, hud, dt) : win->frame(shown, hud, dt);
          if (in.quit) break;
          if (in.closed) {
            win.reset();
            if (!quiet) std::fprintf(stderr, "d2m live: window closed; the engine runs on (Ctrl-C to stop)\n");
          }
        }
        sleep_ms(4);
      } else {
        sleep_ms(jack ? 20 : 50);
      }
      // The silence gate's state, said when it changes, once the gate has heard a whole window: a dancer
      // that waits for a line-in set too low is then explained on the spot.
      if (!quiet && engine->audio_time() >= 1.5) {
        const LiveStats st = engine->stats();
        if (gate_said < 0 || st.input_quiet != (gate_said == 1)) {
          gate_said = st.input_quiet ? 1 : 0;
          if (st.input_quiet)
            std::fprintf(stderr, "d2m live: the input is quiet (%.0f dBFS, below the %.0f dBFS gate): no beats until music plays; if it is playing, raise the input's gain\n",
                         st.input_dbfs, engine->analyzer().silence_dbfs());
          else
            std::fprintf(stderr, "d2m live: music at %.0f dBFS: tracking the beat\n", st.input_dbfs);
        }
      }
      // Whether the audio agrees with the source followed, said when it changes (the switches themselves
      // are said by the engine as they happen).
      if (!quiet) {
        const BeatStatus bs = engine->beat_status();
        const int agree = bs.active == BeatSourceKind::Audio ? -2 : bs.audio_agrees;
        if (agree != agree_said) {
          if (agree != -2 && agree_said != -2) std::fprintf(stderr, "d2m live: beat: %s\n", beat_status_text(bs).c_str());
          agree_said = agree;
        }
      }
      if (src && src->frame_origin() != 0) engine->set_frame_origin(src->frame_origin() - frames_at_connect);
      if (duration > 0 && engine->audio_time() >= duration) break;
      if (src && src->alive()) continue;
      if (!file.empty() && play_jack) {
        if (!static_cast<JackPlaySource*>(src.get())->server_alive()) throw InputError("the JACK server stopped during playback");
        break;  // the song has ended
      }
      if (!file.empty()) {
        auto* fs = static_cast<FileSource*>(src.get());
        if (fs->failed()) throw InputError(fs->error());
        break;  // the song has ended
      }
      if (was_alive) {
        std::fprintf(stderr, "d2m live: the audio input went away (%s); holding over, trying to reconnect\n",
                     jack ? "JACK server stopped" : "device stopped");
        was_alive = false;
        src.reset();
      }
      const auto now = std::chrono::steady_clock::now();
      if (now - last_try < std::chrono::milliseconds(500)) continue;
      last_try = now;
      try {
        std::unique_ptr<AudioSource> again;
        if (jack) again = std::make_unique<JackSource>(client, connect);
        else again = std::make_unique<PortAudioSource>(device, rate, period);
        if (again->sample_rate() != cfg.input_rate) {
          std::fprintf(stderr, "d2m live: the input came back at %.0f Hz, not %.0f Hz; waiting\n", again->sample_rate(), cfg.input_rate);
          continue;
        }
        frames_at_connect = static_cast<std::int64_t>(engine->audio_time() * cfg.input_rate);
        again->start(cb);
        src = std::move(again);
        was_alive = true;
        std::fprintf(stderr, "d2m live: reconnected: %s\n", src->describe().c_str());
      } catch (const InputError&) {
        // not back yet
      }
    }
    if (src) src->stop();
    if (osc_input) osc_input->stop();
    if (clock_src) clock_src->stop();
    if (link_src) link_src->stop();
    engine->stop();
    if (osc_out) osc_out->stop();
    if (vmc_out) vmc_out->stop();
    for (const auto* o : {osc_out.get(), vmc_out.get()})
      if (o && !quiet)
        std::fprintf(stderr, "d2m live: %s: %llu %s sent, %llu send errors, %llu events dropped\n", o == osc_out.get() ? "OSC" : "VMC",
                     static_cast<unsigned long long>(o->messages_sent()), o == osc_out.get() ? "messages" : "bundles",
                     static_cast<unsigned long long>(o->send_errors()),
                     static_cast<unsigned long long>(o->events_dropped()));
    if (link_out) {
      if (!quiet)
        std::fprintf(stderr, "d2m live: Link: %llu beats published, %zu peers at the end\n",
                     static_cast<unsigned long long>(link_out->beats_published()), link_out->peers());
      link_out->stop();
    }
    const LiveStats s = engine->stats();
    if (!quiet)
      std::fprintf(stderr,
                   "d2m live: %.1f s of audio, %llu beats, %llu keyframes (%llu on a beat), %llu poses, %llu events dropped, %llu xruns "
                   "(%.1f ms of input missed, taken as time that passed), look-ahead at least %.2f s, %llu replans, %llu holdovers\n",
                   engine->audio_time(), static_cast<unsigned long long>(s.beats), static_cast<unsigned long long>(s.keyframes),
                   static_cast<unsigned long long>(s.locked_keyframes), static_cast<unsigned long long>(s.poses),
                   static_cast<unsigned long long>(s.dropped_events), static_cast<unsigned long long>(src ? src->xruns() : 0),
                   src ? static_cast<double>(src->missed_frames()) * 1000.0 / cfg.input_rate : 0.0, s.min_planned_ahead_s, static_cast<unsigned long long>(s.replans), static_cast<unsigned long long>(s.holdovers));
    if (!quiet) {
      std::fprintf(stderr, "d2m live: beat source at the end: %s\n", beat_status_text(engine->beat_status()).c_str());
      if (osc_input)
        std::fprintf(stderr, "d2m live: OSC in: %llu messages taken, %llu ignored\n", static_cast<unsigned long long>(osc_input->taken()),
                     static_cast<unsigned long long>(osc_input->ignored()));
      if (clock_src) std::fprintf(stderr, "d2m live: MIDI clock: %llu clocks\n", static_cast<unsigned long long>(clock_src->clocks()));
    }
    if (s.dropped_writes > 0)
      std::fprintf(stderr, "d2m live: the disk fell behind: %llu event-log lines and recorded frames were dropped\n",
                   static_cast<unsigned long long>(s.dropped_writes));
  });
}

void add_play(CLI::App& app) {
  auto* cmd = app.add_subcommand("play", stage_about("play"));
  static bool jack = false;
  static std::string song, connect, client = "d2m-play";
  cmd->add_option("song", song, "Audio file")->required()->check(CLI::ExistingFile);
  cmd->add_flag("--jack", jack, "Play into JACK (the only output for now)")->required();
  cmd->add_option("--connect", connect, "Connect the output to this port (\"system\" for the first playback port)");
  cmd->add_option("--client-name", client, "JACK client name")->capture_default_str();
  cmd->callback([] {
    JackPlayer player(client, song, connect);
    player.start();
    while (!player.finished()) sleep_ms(10);
    if (!player.server_alive()) throw InputError("the JACK server stopped during playback");
    std::printf("first_frame %lld rate %.0f\n", static_cast<long long>(player.first_frame()), player.sample_rate());
    std::fflush(stdout);
    sleep_ms(200);  // let the last period drain
  });
}

void add_devices(CLI::App& app) {
  auto* cmd = app.add_subcommand("devices", stage_about("devices"));
  static bool verbose = false;
  cmd->add_flag("--verbose", verbose, "Also show ALSA's and JACK's own messages");
  cmd->callback([] {
    set_audio_library_verbose(verbose);
    const auto devices = list_audio_devices();
    if (devices.empty()) std::printf("no audio devices (a machine without a sound card; use --jack or --file)\n");
    for (const auto& d : devices)
      std::printf("%3d  %-40s  %-10s  in %2d  out %2d  %6.0f Hz%s%s\n", d.index, d.name.c_str(), d.host_api.c_str(), d.max_input_channels,
                  d.max_output_channels, d.default_rate, d.default_input ? "  default input" : "", d.default_output ? "  default output" : "");
  });
}

}  // namespace d2m::cli
