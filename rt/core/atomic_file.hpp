#pragma once
// Output files appear whole or not at all: content goes to a temporary file beside the target,
// which is renamed over it only after everything was written and flushed.
#include <functional>
#include <iosfwd>
#include <string>

namespace d2m {

// Calls `write` with a stream to a temporary file; on success renames it to `path`.
// Throws InputError if the directory is not writable, and removes the temporary on any failure.
void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write);

// The same for writers that need a file name (libsndfile, for one): `write` fills the temporary path.
void write_path_atomically(const std::string& path, const std::function<void(const std::string& tmp_path)>& write);

}  // namespace d2m
