// hash: SHA-256 against the FIPS 180-4 examples and NIST CAVP (SHA256ShortMsg.rsp) vectors, both
// implementations, every split of a message into Update() calls, and coreutils' sha256sum on the
// shared mocap clips (an independent implementation).
#include "hash/sha256.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "support/paths.h"

namespace mwarp::hash {
namespace {

struct Vector {
  std::string message;
  const char* digest;
};

std::string Bytes(std::initializer_list<unsigned char> b) {
  return std::string(b.begin(), b.end());
}

std::vector<Vector> KnownVectors() {
  return {
      // FIPS 180-4 / "SHA-256 examples" (NIST CSRC, Cryptographic Standards and Guidelines).
      {"abc", "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"},
      {"abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq",
       "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1"},
      {"abcdefghbcdefghicdefghijdefghijkefghijklfghijklmghijklmnhijklmnoijklmnopjklmnopqklmnopqrlm"
       "nopqrsmnopqrstnopqrstu",
       "cf5b16a778af8380036ce59e7b0492370b249b11e8f07a51afac45037afee9d1"},
      {std::string(1000000, 'a'),
       "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0"},
      // NIST CAVP SHA256ShortMsg.rsp, Len = 0, 8, 16, 24.
      {"", "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855"},
      {Bytes({0xd3}), "28969cdfa74a12c82f3bad960b0b000aca2ac329deea5c2328ebc6f2ba9802c1"},
      {Bytes({0x11, 0xaf}), "5ca7133fa735326081558ac312c620eeca9970d1e70a4b95533d956f072d1f98"},
      {Bytes({0xb4, 0x19, 0x0e}),
       "dff2e73091f6c05e528896c4c831b9448653dc2ff043528f6769437bc7b975c2"},
  };
}

std::vector<Sha256Impl> Impls() {
  std::vector<Sha256Impl> impls = {Sha256Impl::kPortable, Sha256Impl::kBest};
  if (HasX86ShaNi()) impls.push_back(Sha256Impl::kX86ShaNi);
  return impls;
}

TEST(Sha256, KnownVectorsBothImplementations) {
  for (Sha256Impl impl : Impls()) {
    for (const Vector& v : KnownVectors()) {
      EXPECT_EQ(Sha256Hex(v.message, impl), v.digest)
          << "impl " << static_cast<int>(impl) << ", message of " << v.message.size() << " bytes";
    }
  }
}

TEST(Sha256, ImplementationReportsWhatItUses) {
  EXPECT_EQ(Sha256(Sha256Impl::kPortable).impl(), Sha256Impl::kPortable);
  const Sha256Impl best = Sha256(Sha256Impl::kBest).impl();
  EXPECT_EQ(best, HasX86ShaNi() ? Sha256Impl::kX86ShaNi : Sha256Impl::kPortable);
  // Asking for the SHA extensions without them falls back to the portable code.
  EXPECT_EQ(Sha256(Sha256Impl::kX86ShaNi).impl(), best);
}

// Every length from 0 to 300 bytes (all padding cases: 55, 56, 63, 64, 119, 120 ...) and random
// splits into Update() calls give the same digest in every implementation.
TEST(Sha256, SplitsAndLengthsAgree) {
  std::mt19937 rng(20240601);
  std::string message(300, '\0');
  for (char& c : message) c = static_cast<char>(rng() & 0xff);
  for (std::size_t len = 0; len <= message.size(); ++len) {
    const std::string_view m(message.data(), len);
    const std::string whole = Sha256Hex(m, Sha256Impl::kPortable);
    for (Sha256Impl impl : Impls()) {
      Sha256 h(impl);
      std::size_t at = 0;
      while (at < len) {
        const std::size_t piece = std::min<std::size_t>(len - at, rng() % 130);
        h.Update(m.substr(at, piece));
        at += piece;
      }
      ASSERT_EQ(Hex(h.Finish()), whole) << "length " << len << ", seed 20240601";
    }
  }
}

TEST(Sha256, FinishStartsANewMessage) {
  Sha256 h;
  h.Update("garbage");
  h.Finish();
  h.Update("ab");
  h.Update("c");
  EXPECT_EQ(Hex(h.Finish()), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

std::string Slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// coreutils' sha256sum, an implementation of its own, on every shared clip.
TEST(Sha256, AgreesWithSha256sumOnTheSharedClips) {
  int clips = 0;
  for (const std::filesystem::path& path : testing::AllMocapFiles()) {
    const std::string command = "sha256sum '" + path.string() + "'";
    FILE* pipe = ::popen(command.c_str(), "r");
    ASSERT_NE(pipe, nullptr);
    char line[65] = {};
    ASSERT_EQ(std::fread(line, 1, 64, pipe), 64u) << command;
    ::pclose(pipe);
    const std::string bytes = Slurp(path);
    for (Sha256Impl impl : Impls()) EXPECT_EQ(Sha256Hex(bytes, impl), line) << path;
    ++clips;
  }
  EXPECT_GE(clips, 20) << "the shared mocap folder " << testing::MocapDir();
}

}  // namespace
}  // namespace mwarp::hash
