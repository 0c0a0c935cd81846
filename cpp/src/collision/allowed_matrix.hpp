#pragma once
// The allowed-collision matrix's file side (docs/collision.md): an SRDF's <disable_collisions>
// and the on-disk cache of a sampled matrix. The sampling itself is in collision_world.cpp (it
// needs the placed shapes).
#include <cstdint>
#include <string>
#include <vector>

#include "freeswing/collision/collision_world.hpp"

namespace freeswing::detail {

// <disable_collisions link1="a" link2="b" reason="Adjacent"/> of an SRDF file (comments
// skipped); InputError naming the file when it cannot be read or holds none.
std::vector<AllowedPair> read_srdf_disabled(const std::string& path);

// FNV-1a 64 over bytes, chained (not cryptographic: a cache key).
std::uint64_t fnv1a(const std::string& bytes, std::uint64_t h = 0xcbf29ce484222325ull);

// The cache file of a key: $XDG_CACHE_HOME/freeswing/allowed_matrix/<key>.tsv, else
// $HOME/.cache/freeswing/allowed_matrix/<key>.tsv; "" when neither is set.
std::string matrix_cache_path(std::uint64_t key);
// Reads a cached matrix (false when absent or unreadable).
bool read_cached_matrix(const std::string& path, std::uint64_t key, std::vector<AllowedPair>& out);
// Writes it atomically (a temporary file renamed over the target); failures are ignored (the
// cache is an optimisation: the matrix is computed again next time).
void write_cached_matrix(const std::string& path, std::uint64_t key, const std::vector<AllowedPair>& pairs);

}  // namespace freeswing::detail
