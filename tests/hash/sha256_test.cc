// hash: SHA-256 against the FIPS 180-4 examples and NIST CAVP (SHA256ShortMsg.rsp) vectors, every
// split of a message into Update() calls, copies and moves, and coreutils' sha256sum on the shared
// mocap clips (an independent implementation).
#include "hash/sha256.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <utility>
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

TEST(Sha256, KnownVectors) {
  for (const Vector& v : KnownVectors()) {
    EXPECT_EQ(Sha256Hex(v.message), v.digest) << "message of " << v.message.size() << " bytes";
    Sha256 h;
    h.Update(v.message);
    EXPECT_EQ(Hex(h.Finish()), v.digest) << "message of " << v.message.size() << " bytes";
  }
}

std::string RandomBytes(std::size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::string s(n, '\0');
  for (char& c : s) c = static_cast<char>(rng() & 0xff);
  return s;
}

// A message of 200 bytes (more than three 64-byte blocks) in two Update() calls, split at every
// position from 0 to 200 (empty pieces included), and in three, split at every pair of positions.
TEST(Sha256, EverySplitGivesTheOneShotDigest) {
  const std::string message = RandomBytes(200, 20240601);
  const std::string whole = Sha256Hex(message);
  const std::string_view m = message;
  Sha256 h;
  for (std::size_t a = 0; a <= m.size(); ++a) {
    h.Update(m.substr(0, a));
    h.Update(m.substr(a));
    ASSERT_EQ(Hex(h.Finish()), whole) << "split at " << a;
    for (std::size_t b = a; b <= m.size(); ++b) {
      h.Update(m.substr(0, a));
      h.Update(m.substr(a, b - a));
      h.Update(m.substr(b));
      ASSERT_EQ(Hex(h.Finish()), whole) << "split at " << a << " and " << b;
    }
  }
}

// Every length from 0 to 300 bytes (all padding cases: 55, 56, 63, 64, 119, 120 ...) in random
// pieces gives the digest of the whole, and one-byte pieces give it too.
TEST(Sha256, RandomPiecesOfEveryLength) {
  std::mt19937 rng(20240601);
  const std::string message = RandomBytes(300, 20240602);
  for (std::size_t len = 0; len <= message.size(); ++len) {
    const std::string_view m(message.data(), len);
    const std::string whole = Sha256Hex(m);
    Sha256 h;
    std::size_t at = 0;
    while (at < len) {
      const std::size_t piece = std::min<std::size_t>(len - at, rng() % 130);
      h.Update(m.substr(at, piece));
      at += piece;
    }
    ASSERT_EQ(Hex(h.Finish()), whole) << "length " << len << ", seed 20240601";
    for (char c : m) h.Update(std::string_view(&c, 1));
    ASSERT_EQ(Hex(h.Finish()), whole) << "length " << len << " byte by byte";
  }
}

// A copy carries the message so far and then goes on alone; a moved-from object is a new one.
TEST(Sha256, CopiesAndMovesAreValues) {
  const char* abc = "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad";
  Sha256 h;
  h.Update("ab");
  Sha256 copy(h);
  h.Update("c");
  copy.Update("c");
  EXPECT_EQ(Hex(copy.Finish()), abc);
  EXPECT_EQ(Hex(h.Finish()), abc);
  h.Update("a");
  Sha256 assigned;
  assigned.Update("garbage");
  assigned = h;
  const Sha256& self = assigned;
  assigned = self;  // self-assignment keeps the message
  assigned.Update("bc");
  EXPECT_EQ(Hex(assigned.Finish()), abc);
  Sha256 moved(std::move(h));
  moved.Update("bc");
  EXPECT_EQ(Hex(moved.Finish()), abc);
  h.Update("abc");  // NOLINT(bugprone-use-after-move): a moved-from object starts a new message
  EXPECT_EQ(Hex(h.Finish()), abc);
  Sha256 moved_from;
  moved_from.Update("xyz");
  Sha256 target;
  target = std::move(moved_from);
  EXPECT_EQ(Hex(moved_from.Finish()), Sha256Hex(""));  // NOLINT(bugprone-use-after-move)
  target.Update("");
  EXPECT_EQ(Hex(target.Finish()), Sha256Hex("xyz"));
  // A vector of hashers grows by moving them.
  std::vector<Sha256> many(3);
  many[1].Update("abc");
  many.resize(100);
  EXPECT_EQ(Hex(many[1].Finish()), abc);
  EXPECT_EQ(Hex(many[99].Finish()), Sha256Hex(""));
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
    EXPECT_EQ(Sha256Hex(bytes), line) << path;
    ++clips;
  }
  EXPECT_GE(clips, 20) << "the shared mocap folder " << testing::MocapDir();
}

}  // namespace
}  // namespace mwarp::hash
