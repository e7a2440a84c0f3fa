#pragma once
// What every d2m JACK client shares: opening one (never starting a server), and naming a port to connect
// to ("system": the first physical port of the right direction).
#include <string>

typedef struct _jack_client jack_client_t;

namespace d2m {

// Throws InputError when no JACK server is running.
jack_client_t* open_jack_client(const std::string& name);
// `flags`: JackPortIsInput or JackPortIsOutput, the direction of the port wanted. Throws InputError for a
// port that does not exist.
std::string resolve_jack_port(jack_client_t* client, const std::string& want, unsigned long flags);

}  // namespace d2m
