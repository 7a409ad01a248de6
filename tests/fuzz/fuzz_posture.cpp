// Fuzz target (libFuzzer): the posture string (parameter `posture`, OccupantConfig.posture).
// parse_posture either refuses the text with std::invalid_argument or returns entries whose text
// (posture_text) parses again to the same joints and rotations; anything else is a finding.
#include <cstdint>
#include <stdexcept>
#include <string_view>

#include "hbm/sim/occupant.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  std::vector<hbm::sim::JointAngle> p;
  try {
    p = hbm::sim::parse_posture(text);
  } catch (const std::invalid_argument&) {
    return 0;
  }
  const auto q = hbm::sim::parse_posture(hbm::sim::posture_text(p));  // must not throw
  if (q.size() != p.size()) __builtin_trap();
  for (size_t i = 0; i < p.size(); ++i) {
    if (q[i].joint != p[i].joint) __builtin_trap();
    if (!p[i].rotation.allFinite()) __builtin_trap();
    // posture_text writes 17 significant digits: the same doubles back.
    if (q[i].rotation != p[i].rotation) __builtin_trap();
  }
  return 0;
}
