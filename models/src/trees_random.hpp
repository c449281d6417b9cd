// Random numbers of the Trees rule set: hashes of a stem's path (parent seed, kind, index) and a slot, never
// of call order, so a stem's draws do not change when other stems appear or vanish.
#pragma once
#include <cmath>
#include <cstdint>

namespace procspace::trees {

enum Kind : uint64_t { kChild = 1, kClone = 2, kBaseClone = 3, kLeaf = 4 };
enum Slot : uint64_t {
  kSlotLength = 1,
  kSlotDown,
  kSlotRotate,
  kSlotRadius,
  kSlotScale,
  kSlotZScale,
  kSlotLeafSize,
  kSlotBaseAzimuth,
  kSlotNoiseX = 1000,
  kSlotNoiseZ = 2000,
  kSlotSplitThreshold = 3000,
  kSlotSplitAngle = 3100,
  kSlotSplitAzimuth = 3200,
  kSlotSplitPosition = 3300,
};

inline uint64_t mix(uint64_t z) {  // splitmix64 finalizer
  z += 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}
inline uint64_t child_seed(uint64_t parent, Kind kind, uint64_t k) {
  return mix(parent ^ mix((kind << 40) + k));
}
inline float uniform(uint64_t seed, uint64_t slot) {  // [0, 1)
  return static_cast<float>(mix(seed ^ mix(slot * 0x632BE59BD9B4E019ULL)) >> 40) * 0x1.0p-24f;
}
inline float symmetric(uint64_t seed, uint64_t slot) {
  return 2.0f * uniform(seed, slot) - 1.0f;
}
// Value noise in [-1, 1], continuous in x >= 0: smoothstep between hashed knots.
inline float noise(uint64_t seed, uint64_t slot, float x) {
  const float i = std::floor(x), f = x - i, s = f * f * (3.0f - 2.0f * f);
  const uint64_t k = slot + static_cast<uint64_t>(i);
  return (1.0f - s) * symmetric(seed, k) + s * symmetric(seed, k + 1);
}

}  // namespace procspace::trees
