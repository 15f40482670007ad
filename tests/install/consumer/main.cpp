// Links the installed aquapath::net: prints the air time of a 48-byte frame at the default
// 300 b/s (1.28 s); exits 1 if the library computes anything else.
#include <cmath>
#include <cstdio>

#include "core/net/channel.h"

int main() {
  const double s = aquapath::core::airtime_s(aquapath::core::ChannelConfig{}, 48);
  std::printf("air time of 48 bytes at 300 b/s: %.2f s\n", s);
  return std::abs(s - 1.28) < 1e-12 ? 0 : 1;
}
