// SHA-256 (FIPS 180-4, "Secure Hash Standard", section 6.2), implemented in the project: content
// hashes of outputs (the report's "output.sha256") and, later, of batch inputs.
//
// Conventions: input is a byte string of any length (also 0); the digest is 32 bytes, big-endian
// words as the standard writes them; Hex() gives 64 lowercase hexadecimal digits, the form
// `sha256sum` prints. Incremental: Update() any number of times with pieces of any size, then
// Finish(); the result equals Sha256Hex() of the concatenation. Finish() resets the object, so it
// can hash another message.
//
// Speed: on x86-64 processors with the SHA extensions (Intel since Goldmont / Ice Lake, AMD since
// Zen) the compression function uses them (bench/hash: about 1.1-1.2 GB/s on one core of the
// development machine, sha256sum about 0.3 GB/s); elsewhere a portable implementation (about
// 0.25 GB/s). Both give the same digest; the choice is made once per process from CPUID, and
// Sha256Impl lets a test or benchmark ask for either.
// Thread safety: distinct objects are independent; one object is not for concurrent use.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace mwarp::hash {

using Sha256Digest = std::array<std::uint8_t, 32>;

enum class Sha256Impl {
  kBest,      // kX86ShaNi when the processor has it, otherwise kPortable
  kPortable,  // plain C++ (FIPS 180-4 section 6.2.2 as written)
  kX86ShaNi,  // x86 SHA extensions (SHA256RNDS2, SHA256MSG1/2); falls back to kPortable without
};

// True when this processor (and build) can run Sha256Impl::kX86ShaNi.
bool HasX86ShaNi();

class Sha256 {
 public:
  explicit Sha256(Sha256Impl impl = Sha256Impl::kBest);
  // Appends bytes to the message.
  void Update(std::string_view bytes);
  // Pads (FIPS 180-4 section 5.1.1), returns the digest of everything since construction or the
  // last Finish(), and starts a new message.
  Sha256Digest Finish();
  // The implementation actually used (kPortable or kX86ShaNi, never kBest).
  Sha256Impl impl() const { return impl_; }

 private:
  void Reset();
  void Blocks(const std::uint8_t* data, std::size_t blocks);
  Sha256Impl impl_;
  std::array<std::uint32_t, 8> state_{};   // H0..H7 (section 5.3.3 initial value after Reset)
  std::uint64_t length_ = 0;               // message bytes so far (the standard counts bits)
  std::array<std::uint8_t, 64> buffer_{};  // a partial block, buffered_ bytes of it valid
  std::size_t buffered_ = 0;
};

// 64 lowercase hexadecimal digits.
std::string Hex(const Sha256Digest& digest);
// Hex(SHA-256(bytes)).
std::string Sha256Hex(std::string_view bytes, Sha256Impl impl = Sha256Impl::kBest);

}  // namespace mwarp::hash
