// SHA-256 throughput (bytes/s) of the project's two implementations and of OpenSSL's libcrypto
// (EVP_Digest* with EVP_sha256(), and with an EVP_MD fetched once), on messages the size of a
// report line (64 B), a page (4 KiB), a large clip (1 MiB) and a batch input (100 MiB), in one
// run, repetitions interleaved, so that the ratios hold on a noisy machine:
//
//   hash_bench --benchmark_min_time=0.5 --benchmark_repetitions=5
//              --benchmark_enable_random_interleaving=true --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <openssl/evp.h>

#include <memory>
#include <string>

#include "hash/sha256.h"

namespace {

void BM_Sha256(benchmark::State& state, mwarp::hash::Sha256Impl impl) {
  const std::string message(static_cast<std::size_t>(state.range(0)), 'm');
  if (mwarp::hash::Sha256(impl).impl() != impl && impl != mwarp::hash::Sha256Impl::kBest) {
    state.SkipWithError("this processor has no SHA extensions");
    return;
  }
  for (auto _ : state) {
    benchmark::DoNotOptimize(mwarp::hash::Sha256Hex(message, impl));
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * state.range(0));
}

// The same work as Sha256Hex (one context per message, hex digest) through libcrypto.
// `md`: EVP_sha256() (libcrypto fetches the implementation at each EVP_DigestInit_ex) or one
// fetched once (EVP_MD_fetch).
void BM_OpenSslEvp(benchmark::State& state, bool fetched) {
  const std::string message(static_cast<std::size_t>(state.range(0)), 'm');
  EVP_MD* md_fetched = fetched ? EVP_MD_fetch(nullptr, "SHA256", nullptr) : nullptr;
  const EVP_MD* md = fetched ? md_fetched : EVP_sha256();
  for (auto _ : state) {
    std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)> ctx(EVP_MD_CTX_new(), EVP_MD_CTX_free);
    mwarp::hash::Sha256Digest d{};
    unsigned size = 0;
    if (!ctx || EVP_DigestInit_ex(ctx.get(), md, nullptr) != 1 ||
        EVP_DigestUpdate(ctx.get(), message.data(), message.size()) != 1 ||
        EVP_DigestFinal_ex(ctx.get(), d.data(), &size) != 1) {
      state.SkipWithError("EVP_Digest* failed");
      return;
    }
    benchmark::DoNotOptimize(mwarp::hash::Hex(d));
  }
  EVP_MD_free(md_fetched);
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * state.range(0));
}

void Sizes(benchmark::internal::Benchmark* b) {
  b->Arg(64)->Arg(4 << 10)->Arg(1 << 20)->Arg(100 << 20);
}

BENCHMARK_CAPTURE(BM_Sha256, portable, mwarp::hash::Sha256Impl::kPortable)->Apply(Sizes);
BENCHMARK_CAPTURE(BM_Sha256, x86_sha_ni, mwarp::hash::Sha256Impl::kX86ShaNi)->Apply(Sizes);
BENCHMARK_CAPTURE(BM_OpenSslEvp, sha256, false)->Apply(Sizes);
BENCHMARK_CAPTURE(BM_OpenSslEvp, fetched, true)->Apply(Sizes);

}  // namespace

BENCHMARK_MAIN();
