#pragma once
// Contact history (tangential stretch and state) keyed by the pair's global ids. Every
// rank keeps the entries of the pairs it evaluates (at least one owned particle); ranks
// sharing a pair update identical copies, because a pair is always evaluated from the
// same data in the same orientation (lower gid first). Entries travel with migrating
// particles and are written to checkpoints.
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "jamflow/interactions/contact.hpp"
#include "jamflow/parallel/migration.hpp"
#include "jamflow/particles/particle_store.hpp"

namespace jamflow::pairs {

struct PairKey {
  GlobalId lo = 0, hi = 0;
  bool operator==(const PairKey& o) const { return lo == o.lo && hi == o.hi; }
};

struct PairKeyHash {
  std::size_t operator()(const PairKey& k) const {
    return std::hash<std::uint64_t>()(static_cast<std::uint64_t>(k.lo) * 0x9E3779B97F4A7C15ULL ^
                                      static_cast<std::uint64_t>(k.hi));
  }
};

/// One history entry as it travels in MPI messages and checkpoints.
struct ContactRecord {
  GlobalId lo, hi;
  Vec3 xi_t;
  std::int32_t state;
};

class ContactBook {
 public:
  using Map = std::unordered_map<PairKey, interactions::ContactHistory, PairKeyHash>;

  interactions::ContactHistory* find(PairKey k);
  const interactions::ContactHistory* find(PairKey k) const;
  void set(PairKey k, const interactions::ContactHistory& h) { map_[k] = h; }
  void erase(PairKey k) { map_.erase(k); }
  std::size_t size() const { return map_.size(); }
  const Map& entries() const { return map_; }
  Map& entries() { return map_; }

  /// Collective: send the entries of migrated particles along with them (MigrationReport),
  /// then drop entries that no longer involve an owned particle of `store`.
  void follow_migration(MPI_Comm comm, const parallel::MigrationReport& report, const ParticleStore& store);

  /// Entries whose lower gid is owned here (each contact exactly once over all ranks when
  /// gathered this way), sorted by key: what checkpoints store.
  std::vector<ContactRecord> owned_records(const ParticleStore& store) const;
  /// Replace the book by the records that involve a particle of `store` (restart).
  void restore(const std::vector<ContactRecord>& records, const ParticleStore& store);

 private:
  Map map_;
};

}  // namespace jamflow::pairs
