/// A participant whose shutdown hangs, for the system tests: it arms the shutdown watchdog as
/// Participant::close() does, then blocks as a hung Fast DDS deletion would. The process must
/// end with exit_code::kShutdownHung (never 0) once AQUAPATH_SHUTDOWN_TIMEOUT_S has passed.

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <thread>

#include "dds/participant.h"

int main(int argc, char** argv) {
  int domain = 0;
  CLI::App app{"aquapath-hang: a participant whose shutdown hangs (tests only)"};
  app.add_option("--domain", domain)->required();
  CLI11_PARSE(app, argc, argv);
  aquapath::dds::Participant participant(domain, "aquapath-hang");
  aquapath::dds::arm_shutdown_watchdog();
  std::this_thread::sleep_for(std::chrono::seconds(60));  // the hang; the watchdog ends it first
  std::fprintf(stderr, "aquapath-hang: the watchdog did not fire\n");
  return 0;
}
