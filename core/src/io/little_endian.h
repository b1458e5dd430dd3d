// little_endian.h - the byte order of the binary files the core writes and reads (PLY, VTP,
// checkpoints): explicit little-endian, whatever the host, one definition for all of them.
#pragma once

#include <bit>
#include <cstdint>
#include <string>

namespace fluid::le {

inline void store32(char* dst, std::uint32_t u) {
  for (int b = 0; b < 4; ++b) dst[b] = static_cast<char>((u >> (8 * b)) & 0xffu);
}
inline std::uint32_t load32(const char* src) {
  std::uint32_t u = 0;
  for (int b = 0; b < 4; ++b) u |= static_cast<std::uint32_t>(static_cast<unsigned char>(src[b])) << (8 * b);
  return u;
}
inline std::uint64_t load64(const char* src) {
  return std::uint64_t{load32(src)} | std::uint64_t{load32(src + 4)} << 32;
}

inline void append32(std::string& out, std::uint32_t u) {
  char b[4];
  store32(b, u);
  out.append(b, 4);
}
inline void append64(std::string& out, std::uint64_t u) {
  append32(out, static_cast<std::uint32_t>(u));
  append32(out, static_cast<std::uint32_t>(u >> 32));
}
// A value as an IEEE-754 binary32 (rounded from double where given one).
inline void append_f32(std::string& out, float f) { append32(out, std::bit_cast<std::uint32_t>(f)); }

}  // namespace fluid::le
