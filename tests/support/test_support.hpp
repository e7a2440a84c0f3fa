#pragma once
// Helpers shared by the test programs: temporary folders, running the d2m binary, finding the shared data.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace d2m::test {

inline std::filesystem::path temp_dir(const std::string& tag) {
  auto base = std::filesystem::temp_directory_path() / ("d2m-test-" + tag + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(base);
  std::filesystem::create_directories(base);
  return base;
}

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void write_text(const std::filesystem::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

struct RunResult {
  int exit_code;
  std::string output;  // stdout and stderr together
};

// Runs a shell command line and collects its stdout; run_d2m runs the d2m executable (path from the
// D2M_BINARY compile definition) with a shell argument string, stdout and stderr together.
inline RunResult run_shell(const std::string& cmd) {
  FILE* p = ::popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int status = ::pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : 128, out};
}
inline RunResult run_d2m(const std::string& args) { return run_shell(std::string(D2M_BINARY) + " " + args + " 2>&1"); }

// ../shared/data from the source tree. Tests that need it skip when it is absent, and fail instead
// when D2M_REQUIRE_DATA=1 (as in CI).
inline std::filesystem::path shared_data() { return std::filesystem::path(D2M_SOURCE_DIR) / ".." / "shared" / "data"; }

#define D2M_REQUIRE_SHARED_DATA(sub)                                                                   \
  do {                                                                                                 \
    if (!std::filesystem::exists(::d2m::test::shared_data() / (sub))) {                                \
      const char* req = std::getenv("D2M_REQUIRE_DATA");                                               \
      if (req && std::string(req) == "1") FAIL() << "D2M_REQUIRE_DATA=1 but " << (sub) << " is missing"; \
      GTEST_SKIP() << "../shared/data/" << (sub) << " is absent: skipping a test that needs real data";  \
    }                                                                                                  \
  } while (0)

}  // namespace d2m::test
