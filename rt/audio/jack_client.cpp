#include "jack_client.hpp"

#include <jack/jack.h>

#include "library_messages.hpp"
#include "rt/core/error.hpp"

namespace d2m {

jack_client_t* open_jack_client(const std::string& name) {
  // libjack prints its own complaints when no server is there; ours below is the one that says what to do.
  route_audio_library_messages();
  jack_status_t status{};
  jack_client_t* c = jack_client_open(name.c_str(), JackNoStartServer, &status);
  if (!c) throw InputError("cannot reach a JACK server (is jackd running?), status 0x" + std::to_string(static_cast<unsigned>(status)));
  return c;
}

std::string resolve_jack_port(jack_client_t* c, const std::string& want, unsigned long flags) {
  if (want != "system") {
    if (!jack_port_by_name(c, want.c_str())) throw InputError("JACK has no port named " + want + " (see jack_lsp)");
    return want;
  }
  const char** ports = jack_get_ports(c, nullptr, JACK_DEFAULT_AUDIO_TYPE, JackPortIsPhysical | flags);
  if (!ports || !ports[0]) {
    if (ports) jack_free(ports);
    throw InputError("JACK has no physical ports to connect to");
  }
  std::string p = ports[0];
  jack_free(ports);
  return p;
}

}  // namespace d2m
