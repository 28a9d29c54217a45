// SHA-256 against the FIPS 180-2 example vectors, and incremental hashing against one-shot hashing.
#include "planner/model/sha256.h"

#include <random>
#include <string>

#include <gtest/gtest.h>

namespace spingrasp {
namespace {

std::string Hex(const std::array<std::uint8_t, 32>& d) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string s;
  for (std::uint8_t b : d) {
    s.push_back(kHex[b >> 4]);
    s.push_back(kHex[b & 15]);
  }
  return s;
}

TEST(Sha256, Fips180Abc) {
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(Sha256, EmptyString) {
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
}

TEST(Sha256, Fips180TwoBlockMessage) {
  EXPECT_EQ(Sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

TEST(Sha256, Fips180MillionA) {
  EXPECT_EQ(Sha256Hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

// Splitting the input anywhere must not change the digest; lengths around the 55/56/64-byte padding
// boundaries exercise the one- and two-block padding paths.
TEST(Sha256, IncrementalEqualsOneShot) {
  std::mt19937 rng(20130501);
  for (std::size_t length : {0u, 1u, 55u, 56u, 57u, 63u, 64u, 65u, 119u, 120u, 128u, 1000u}) {
    std::string data(length, '\0');
    for (char& c : data) c = static_cast<char>(rng() & 0xff);
    const std::string expected = Sha256Hex(data);
    for (int trial = 0; trial < 5; ++trial) {
      Sha256 h;
      std::size_t pos = 0;
      while (pos < length) {
        const std::size_t chunk = std::min<std::size_t>(length - pos, 1 + rng() % 70);
        h.Update(data.data() + pos, chunk);
        pos += chunk;
      }
      EXPECT_EQ(Hex(h.Finish()), expected) << "length " << length;
    }
  }
}

TEST(Sha256, OneBitChangesDigest) {
  EXPECT_NE(Sha256Hex("abc"), Sha256Hex("abd"));
}

}  // namespace
}  // namespace spingrasp
