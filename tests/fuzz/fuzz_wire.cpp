// libFuzzer target: the wire deserializer (idl/wire.h), what every node and the emulator run on
// each sample they take. Input: one byte choosing the frame type, then the serialized payload.
// A payload is either rejected with a reason or decodes to a valid frame whose serialization
// decodes again to the same bytes, of the size cdr_size charges.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "idl/wire.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace wire = aquapath::wire;
  if (size < 1) return 0;
  const std::size_t type = data[0] % wire::kTypeCount;
  const wire::Decoded d = wire::deserialize(type, data + 1, size - 1);
  if (!d) {
    if (d.error.empty()) std::abort();  // a refusal always says why
    return 0;
  }
  if (wire::validate(*d.frame)) std::abort();  // decoded frames are valid
  const std::vector<std::uint8_t> bytes = wire::serialize(*d.frame);
  if (bytes.size() != wire::cdr_size(*d.frame)) std::abort();
  const wire::Decoded again = wire::deserialize(type, bytes);
  if (!again || wire::serialize(*again.frame) != bytes) std::abort();
  return 0;
}
