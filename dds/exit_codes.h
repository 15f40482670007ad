#pragma once
/// Exit codes of the distributed run's processes and of deploy/run.sh, in one place (README
/// "Exit codes" documents them; run.sh uses the same numbers).

namespace aquapath::dds::exit_code {

constexpr int kOk = 0;              ///< every run ended ok (a node process: shut down as ordered)
constexpr int kError = 1;           ///< could not start, or an internal error (the message says which)
constexpr int kBadInput = 2;        ///< a bad option or scenario; nothing was started
constexpr int kRunFailed = 3;       ///< a run ended `failed` (the report is written and says why)
constexpr int kEmulatorSilent = 4;  ///< node processes: the channel emulator never came, or DDS found it gone
constexpr int kRunCollision = 5;    ///< another run with the same name is active on the domain: refused
constexpr int kShutdownHung = 6;    ///< Fast DDS did not shut down within the watchdog's bound
constexpr int kSignalBase = 128;    ///< + the signal: stopped by SIGINT (130) or SIGTERM (143)

}  // namespace aquapath::dds::exit_code
