// SHA-256 (FIPS 180-4, "Secure Hash Standard"), computed by OpenSSL's libcrypto through its EVP
// interface (EVP_DigestInit_ex / EVP_DigestUpdate / EVP_DigestFinal_ex): content hashes of outputs
// (the report's "output.sha256"), of batch inputs and manifests, and the short names io gives its
// lock and temporary files.
//
// Conventions: input is a byte string of any length (also 0); the digest is 32 bytes, big-endian
// words as the standard writes them; Hex() gives 64 lowercase hexadecimal digits, the form
// `sha256sum` prints. Incremental: Update() any number of times with pieces of any size, then
// Finish(); the result equals Sha256Hex() of the concatenation. Finish() resets the object, so it
// can hash another message.
//
// Value semantics: a copy carries the message so far (both then go on independently); a
// moved-from object is an empty one, as if newly constructed.
// Errors: every object owns one libcrypto context. Running out of memory for it (construction, a
// copy, or the first use of a moved-from object) throws std::bad_alloc; a libcrypto call that
// fails otherwise (an OpenSSL configuration whose providers offer no SHA-256) throws
// std::runtime_error naming the call. The object is then still safe to destroy.
// Speed: libcrypto chooses its code for the processor at run time (the x86 SHA extensions where
// present, else SIMD or plain code); bench/hash measures it, and the README gives the figures
// against the project's former hand-written implementation and against sha256sum.
// Thread safety: distinct objects are independent (libcrypto needs no set-up call); one object is
// not for concurrent use.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

struct evp_md_ctx_st;  // OpenSSL's EVP_MD_CTX (<openssl/evp.h> stays out of the includers)

namespace mwarp::hash {

using Sha256Digest = std::array<std::uint8_t, 32>;

class Sha256 {
 public:
  Sha256();
  Sha256(const Sha256& other);
  Sha256& operator=(const Sha256& other);
  Sha256(Sha256&& other) noexcept;
  Sha256& operator=(Sha256&& other) noexcept;
  ~Sha256() = default;

  // Appends bytes to the message.
  void Update(std::string_view bytes);
  // Returns the digest of everything since construction or the last Finish(), and starts a new
  // message.
  Sha256Digest Finish();

 private:
  struct FreeContext {
    void operator()(evp_md_ctx_st* ctx) const;
  };
  // The context, initialised for a new message if it is not (after Finish(), or a move).
  evp_md_ctx_st* Context();
  std::unique_ptr<evp_md_ctx_st, FreeContext> ctx_;  // null: moved from
  bool started_ = false;  // ctx_ is initialised for SHA-256 (Finish() leaves it not)
};

// 64 lowercase hexadecimal digits.
std::string Hex(const Sha256Digest& digest);
// Hex(SHA-256(bytes)).
std::string Sha256Hex(std::string_view bytes);

}  // namespace mwarp::hash
