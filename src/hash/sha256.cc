#include "hash/sha256.h"

#include <openssl/err.h>
#include <openssl/evp.h>

#include <new>
#include <stdexcept>
#include <utility>

namespace mwarp::hash {

namespace {

// Throws for a failed libcrypto call, with the first error this thread queued (emptying the queue).
[[noreturn]] void Fail(const char* call) {
  std::string message = std::string("SHA-256: ") + call + " failed";
  if (const unsigned long e = ERR_get_error(); e != 0) {
    char text[256];
    ERR_error_string_n(e, text, sizeof text);
    message += std::string(": ") + text;
  }
  ERR_clear_error();
  throw std::runtime_error(message);
}

// SHA-256 as the default library context provides it, fetched once for the process: with
// EVP_sha256() libcrypto would look the implementation up again at every EVP_DigestInit_ex, which
// about doubles the cost of hashing a short message. Thread-safe (a function-local static); never
// freed.
const EVP_MD* Sha256Md() {
  static EVP_MD* const md = EVP_MD_fetch(nullptr, "SHA256", nullptr);
  return md;
}

void Init(EVP_MD_CTX* ctx) {
  const EVP_MD* md = Sha256Md();
  if (md == nullptr) Fail("EVP_MD_fetch(SHA256)");
  if (EVP_DigestInit_ex(ctx, md, nullptr) != 1) Fail("EVP_DigestInit_ex");
}

}  // namespace

void Sha256::FreeContext::operator()(evp_md_ctx_st* ctx) const { EVP_MD_CTX_free(ctx); }

Sha256::Sha256() { Context(); }

Sha256::Sha256(const Sha256& other) {
  if (!other.started_) {
    Context();
    return;
  }
  ctx_.reset(EVP_MD_CTX_new());  // freed by ctx_'s destructor if the copy throws
  if (!ctx_) throw std::bad_alloc();
  if (EVP_MD_CTX_copy_ex(ctx_.get(), other.ctx_.get()) != 1) Fail("EVP_MD_CTX_copy_ex");
  started_ = true;
}

Sha256& Sha256::operator=(const Sha256& other) {
  if (this != &other) *this = Sha256(other);  // copy, then move: *this is unchanged on failure
  return *this;
}

Sha256::Sha256(Sha256&& other) noexcept
    : ctx_(std::move(other.ctx_)), started_(std::exchange(other.started_, false)) {}

Sha256& Sha256::operator=(Sha256&& other) noexcept {
  ctx_ = std::move(other.ctx_);
  started_ = std::exchange(other.started_, false);
  return *this;
}

evp_md_ctx_st* Sha256::Context() {
  if (!ctx_) {
    ctx_.reset(EVP_MD_CTX_new());
    if (!ctx_) throw std::bad_alloc();
  }
  if (!started_) {
    Init(ctx_.get());
    started_ = true;
  }
  return ctx_.get();
}

void Sha256::Update(std::string_view bytes) {
  if (EVP_DigestUpdate(Context(), bytes.data(), bytes.size()) != 1) Fail("EVP_DigestUpdate");
}

Sha256Digest Sha256::Finish() {
  EVP_MD_CTX* ctx = Context();
  Sha256Digest digest{};
  unsigned size = 0;
  const int ok = EVP_DigestFinal_ex(ctx, digest.data(), &size);
  started_ = false;  // the next Update() or Finish() begins a new message
  if (ok != 1 || size != digest.size()) Fail("EVP_DigestFinal_ex");
  return digest;
}

std::string Hex(const Sha256Digest& digest) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string s(64, '0');
  for (std::size_t i = 0; i < digest.size(); ++i) {
    s[2 * i] = kDigits[digest[i] >> 4];
    s[2 * i + 1] = kDigits[digest[i] & 15];
  }
  return s;
}

std::string Sha256Hex(std::string_view bytes) {
  Sha256 h;
  h.Update(bytes);
  return Hex(h.Finish());
}

}  // namespace mwarp::hash
