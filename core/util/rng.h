#pragma once
// Seeded random numbers that are the same on every platform and library
// version (std::uniform_real_distribution is not): xoshiro256** seeded by
// SplitMix64. All randomness in pacstudio comes from one of these, passed in.
#include <cstdint>
#include <cstddef>
#include <filesystem>
#include <string>

namespace pac {

// SplitMix64 step: also a good hash for combining seeds.
std::uint64_t SplitMix64(std::uint64_t& state);
// A seed for stream `index` of `seed` (and a salt, e.g. a task's name hash).
std::uint64_t DeriveSeed(std::uint64_t seed, std::uint64_t index, std::uint64_t salt = 0);
// FNV-1a of a string, for salts.
std::uint64_t HashString(const char* s);
// FNV-1a of a file's bytes (which dataset or checkpoint a result came from); 0 if it cannot be read.
std::uint64_t HashFile(const std::filesystem::path& file);

// FNV-1a (64 bits) over several pieces in turn: what a certificate's hashes are.
class Fnv1a {
 public:
  Fnv1a& Add(const void* data, std::size_t bytes);
  Fnv1a& Add(const std::string& s);  // its bytes, then a 0 byte (so "ab","c" differs from "a","bc")
  Fnv1a& AddDouble(double v);        // its IEEE 754 bytes, little-endian
  // A file's bytes (its length first); a file that cannot be read adds a marker saying so.
  Fnv1a& AddFile(const std::filesystem::path& file);
  std::uint64_t value() const { return h_; }

 private:
  std::uint64_t h_ = 1469598103934665603ull;
};
// "fnv1a64:" and 16 hex digits: hashes as certificates write them.
std::string HashHex(std::uint64_t h);

class Rng {
 public:
  explicit Rng(std::uint64_t seed);
  std::uint64_t Next();
  double Uniform();                    // [0, 1) with 53 random bits
  double Uniform(double lo, double hi);  // [lo, hi)
  int UniformInt(int lo, int hi);      // [lo, hi], inclusive
  double Normal();                     // standard normal (Box-Muller, one of each pair)

 private:
  std::uint64_t s_[4];
};

}  // namespace pac
