#include "jamflow/pairs/contact_book.hpp"

#include <algorithm>
#include <unordered_set>

#include "jamflow/parallel/exchange.hpp"

namespace jamflow::pairs {

namespace {
std::unordered_set<GlobalId> local_gids(const ParticleStore& s, std::size_t n) {
  return {s.gid.begin(), s.gid.begin() + static_cast<std::ptrdiff_t>(n)};
}
ContactRecord to_record(const PairKey& k, const interactions::ContactHistory& h) {
  return {k.lo, k.hi, h.xi_t, static_cast<std::int32_t>(h.state)};
}
interactions::ContactHistory to_history(const ContactRecord& r) {
  interactions::ContactHistory h;
  h.xi_t = r.xi_t;
  h.state = static_cast<interactions::ContactState>(r.state);
  return h;
}
}  // namespace

interactions::ContactHistory* ContactBook::find(PairKey k) {
  auto it = map_.find(k);
  return it == map_.end() ? nullptr : &it->second;
}

const interactions::ContactHistory* ContactBook::find(PairKey k) const {
  auto it = map_.find(k);
  return it == map_.end() ? nullptr : &it->second;
}

void ContactBook::follow_migration(MPI_Comm comm, const parallel::MigrationReport& report, const ParticleStore& store) {
  const int p = static_cast<int>(report.sent_to.size());
  std::vector<std::vector<ContactRecord>> out(p);
  for (int r = 0; r < p; ++r) {
    if (report.sent_to[r].empty()) continue;
    std::unordered_set<GlobalId> moved(report.sent_to[r].begin(), report.sent_to[r].end());
    for (const auto& [k, h] : map_)
      if (moved.count(k.lo) || moved.count(k.hi)) out[r].push_back(to_record(k, h));
  }
  auto in = parallel::exchange_all_to_all(comm, out);
  for (const auto& from : in)
    for (const auto& rec : from) map_[{rec.lo, rec.hi}] = to_history(rec);
  const auto owned = local_gids(store, store.n_owned);
  for (auto it = map_.begin(); it != map_.end();) {
    if (owned.count(it->first.lo) || owned.count(it->first.hi))
      ++it;
    else
      it = map_.erase(it);
  }
}

std::vector<ContactRecord> ContactBook::owned_records(const ParticleStore& store) const {
  const auto owned = local_gids(store, store.n_owned);
  std::vector<ContactRecord> recs;
  for (const auto& [k, h] : map_)
    if (owned.count(k.lo)) recs.push_back(to_record(k, h));
  std::sort(recs.begin(), recs.end(),
            [](const ContactRecord& a, const ContactRecord& b) { return a.lo != b.lo ? a.lo < b.lo : a.hi < b.hi; });
  return recs;
}

void ContactBook::restore(const std::vector<ContactRecord>& records, const ParticleStore& store) {
  map_.clear();
  const auto owned = local_gids(store, store.n_owned);
  for (const auto& r : records)
    if (owned.count(r.lo) || owned.count(r.hi)) map_[{r.lo, r.hi}] = to_history(r);
}

}  // namespace jamflow::pairs
