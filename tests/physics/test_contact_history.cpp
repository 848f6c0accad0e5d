// Contact history through the distributed engine:
//  (a) a contact's tangential stretch survives its pair moving between ranks (Domain::rebuild ->
//      ContactBook::follow_migration): after every move the entry exists, bitwise unchanged, on
//      exactly the ranks that own one of the two particles (the ranks that evaluate the pair);
//  (b) the Coulomb cone |kt_hat xi_t| <= mu F_n (method 3.4) holds for every contact after every
//      update_contacts of a sheared, randomly driven, compressed configuration, and the copies of
//      one contact held by different ranks stay bitwise identical.
#include <gtest/gtest.h>

#include <cstring>
#include <map>
#include <set>

#include "physics_support.hpp"

namespace jamflow::physics_test {
namespace {

pairs::InteractionModel friction_model() {
  pairs::InteractionModel m;
  m.contact.mu = 1.0;
  m.set_normal_stiffness(1e4);
  return m;
}

/// Every contact entry of every rank, gathered on rank 0: (lo, hi, xi_x, xi_y, xi_z, state, rank).
std::vector<std::array<double, 7>> gather_entries(const pairs::ContactBook& book) {
  std::vector<double> mine;
  for (const auto& [k, h] : book.entries())
    for (double v : {double(k.lo), double(k.hi), h.xi_t.x, h.xi_t.y, h.xi_t.z, double(h.state), double(comm_rank())})
      mine.push_back(v);
  const int size = comm_size();
  int n = static_cast<int>(mine.size());
  std::vector<int> counts(size), displs(size, 0);
  MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  int total = 0;
  for (int p = 0; p < size; ++p) {
    displs[p] = total;
    total += counts[p];
  }
  std::vector<double> all(comm_rank() == 0 ? total : 0);
  MPI_Gatherv(mine.data(), n, MPI_DOUBLE, all.data(), counts.data(), displs.data(), MPI_DOUBLE, 0, MPI_COMM_WORLD);
  std::vector<std::array<double, 7>> out(all.size() / 7);
  for (std::size_t k = 0; k < out.size(); ++k) std::copy_n(all.begin() + 7 * k, 7, out[k].begin());
  return out;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

/// Owner rank of every gid, on rank 0.
std::vector<int> owners_by_gid(const ParticleStore& s, std::size_t n) {
  const auto t = gather_by_gid(s, std::vector<double>(s.n_owned, double(comm_rank())), 1, n);
  return std::vector<int>(t.begin(), t.end());
}

class ContactMigration : public ::testing::Test {
 protected:
  void SetUp() override {
    if (comm_size() < 2) GTEST_SKIP() << "needs at least 2 ranks";
  }
};

TEST_F(ContactMigration, StretchFollowsThePairAcrossRanks) {
  const int P = comm_size();
  const auto model = friction_model();
  const Box box{12.0, 12.0, 12.0};
  dynamics::Domain domain(MPI_COMM_WORLD, box, max_pair_range(model, 1.4), kSkin, 1e9);
  // Stripes in y: rank r owns the columns iy with iy * P / ny == r; first boundary at y_b.
  const auto& grid = domain.decomposition().grid();
  std::vector<int> owners(grid.count());
  for (int iy = 0; iy < grid.ny; ++iy)
    for (int iz = 0; iz < grid.nz; ++iz) owners[grid.index(iy, iz)] = iy * P / grid.ny;
  int first_iy_of_rank1 = 0;
  while (first_iy_of_rank1 * P / grid.ny < 1) ++first_iy_of_rank1;
  const double y_b = first_iy_of_rank1 * grid.wy;

  // A (gid 0, a = 1) and B (gid 1, a = 1.4) overlapping (h = -0.004), both below y_b; a third
  // particle far away.
  Configuration c;
  c.box = box;
  const Vec3 n = Vec3{1.0, 0.3, 0.2} / norm(Vec3{1.0, 0.3, 0.2});
  const Vec3 xa{6.0, y_b - 0.9, 6.0};
  const Vec3 xb = xa + (2.4 * (1.0 - 0.002)) * n;
  c.radius = {1.0, 1.4, 1.0};
  c.position = {xa, xb, Vec3{1.0, wrap_periodic(y_b + 5.0, 12.0), 1.0}};
  ASSERT_LT(xb.y, y_b);

  const LeesEdwards le(box);
  ParticleStore store;
  pairs::ContactBook book;
  domain.distribute(c, store);
  domain.decomposition().assign_owners(owners);
  domain.rebuild(le, store, book, pair_range_of(model));

  // The history: a stretch of irrational-looking bits, sticking.
  interactions::ContactHistory hist;
  hist.xi_t = 1e-3 * (cross(n, Vec3{0.0, 0.0, 1.0}) / norm(cross(n, Vec3{0.0, 0.0, 1.0}))) * (1.0 / 3.0);
  hist.state = interactions::ContactState::sticking;
  const pairs::PairKey key{0, 1};
  bool owns_one = false;
  for (std::size_t i = 0; i < store.n_owned; ++i) owns_one = owns_one || store.gid[i] == 0 || store.gid[i] == 1;
  if (owns_one) book.set(key, hist);

  // Move A and B by dy (owned copies), rebuild, and check who holds the entry.
  auto move_and_check = [&](double dy, const char* what) {
    for (std::size_t i = 0; i < store.n_owned; ++i)
      if (store.gid[i] <= 1) {
        store.position[i].y += dy;
        le.wrap(store.position[i]);
      }
    domain.rebuild(le, store, book, pair_range_of(model));
    // Every rank that evaluates the pair finds its history (evaluate_forces throws otherwise).
    const auto in = pairs::matrix_pairs(le, store, domain.pairs(), model, kSkin);
    const auto ps = pairs::evaluate_pairs(le, store, domain.pairs(), in, model);
    bool evaluates = false;
    for (const auto& p : ps) evaluates = evaluates || (store.gid[p.i] == 0 && store.gid[p.j] == 1 && p.contact);
    EXPECT_NO_THROW(pairs::evaluate_forces(store, ps, book, model)) << what;
    const int evaluates_i = evaluates ? 1 : 0;
    std::vector<int> evaluating(P);
    MPI_Gather(&evaluates_i, 1, MPI_INT, evaluating.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
    const auto own = owners_by_gid(store, c.size());
    const auto entries = gather_entries(book);
    if (comm_rank() != 0) return;
    const std::set<int> expected{own[0], own[1]};
    std::set<int> holders;
    for (const auto& e : entries) {
      ASSERT_EQ(e[0], 0.0) << what;
      ASSERT_EQ(e[1], 1.0) << what;
      holders.insert(static_cast<int>(e[6]));
      EXPECT_TRUE(same_bits(e[2], hist.xi_t.x) && same_bits(e[3], hist.xi_t.y) && same_bits(e[4], hist.xi_t.z))
          << what << ": stretch changed on rank " << e[6];
      EXPECT_EQ(e[5], double(hist.state)) << what;
    }
    EXPECT_EQ(holders, expected) << what << ": the entry must live exactly on the owners of A and B";
    for (int r = 0; r < P; ++r) EXPECT_EQ(evaluating[r] == 1, expected.count(r) == 1) << what << ", rank " << r;
  };
  move_and_check(0.0, "before any move");
  move_and_check(0.5, "B crosses y_b (pair split over two ranks)");
  move_and_check(1.0, "A follows B (pair on one rank again)");
  move_and_check(-3.0, "both move back below y_b");
}

// Deterministic pseudo-random non-affine velocity of a particle at a step.
Vec3 driven_velocity(GlobalId g, int step, double amplitude) {
  const double s = 1.7 * double(g) + 2.3 * step;
  return amplitude * Vec3{std::sin(s), std::sin(1.3 * s + 0.9), std::cos(0.7 * s + 2.1)};
}

TEST(CoulombCone, NeverViolatedAndCopiesStayIdentical) {
  const auto model = friction_model();
  const Configuration config = compressed_configuration(100, 0.60, 0.99, 5);
  DistributedSystem sys(config, model);
  for (const auto& p : reference_pairs(config, model))
    if (p.contact) sys.contacts.set({GlobalId(p.i), GlobalId(p.j)}, interactions::start_contact(model.contact));
  sys.rebuild();  // keeps only the entries of pairs with an owned particle

  const double dt = 4e-3, rate = 1.0;
  long long sliding_seen = 0, checked = 0;
  for (int step = 0; step < 12; ++step) {
    std::vector<Vec3> u(sys.store.size()), w(sys.store.size());
    for (std::size_t i = 0; i < sys.store.n_owned; ++i) {
      u[i] = driven_velocity(sys.store.gid[i], step, 0.6);
      w[i] = driven_velocity(sys.store.gid[i] + 1000, step, 0.6);
    }
    sys.domain.forward(u);
    sys.domain.forward(w);
    std::vector<Vec3> n_old(sys.pairs.size()), v_surface(sys.pairs.size());
    for (std::size_t k = 0; k < sys.pairs.size(); ++k) {
      n_old[k] = sys.pairs[k].n;
      v_surface[k] = pairs::contact_surface_velocity(sys.pairs[k], sys.store, u, w, rate);
    }
    // Move the owned particles with their total velocity, then refresh the ghosts.
    for (std::size_t i = 0; i < sys.store.n_owned; ++i) {
      sys.store.position[i] += dt * (u[i] + LeesEdwards::affine_velocity(sys.store.position[i], rate));
    }
    sys.le.advance(rate * dt);
    for (std::size_t i = 0; i < sys.store.n_owned; ++i) sys.le.wrap(sys.store.position[i]);
    sys.domain.forward_state(sys.store);
    sys.evaluate();
    const pairs::ContactBook previous = sys.contacts;
    pairs::update_contacts(sys.pairs, sys.store, n_old, v_surface, dt, previous, sys.contacts, model);

    for (const auto& p : sys.pairs) {
      if (!p.contact) continue;
      const auto* h = sys.contacts.find({sys.store.gid[p.i], sys.store.gid[p.j]});
      ASSERT_NE(h, nullptr);
      const double ai = sys.store.radius[p.i], aj = sys.store.radius[p.j];
      const double ft = interactions::tangential_stiffness(ai, aj, model.contact.kt) * norm(h->xi_t);
      const double fn = interactions::normal_spring_force(ai, aj, p.h, model.contact.kn);
      EXPECT_LE(ft, model.contact.mu * fn * (1.0 + 1e-12)) << "step " << step;
      EXPECT_LE(std::fabs(dot(h->xi_t, p.n)), 1e-12 * std::max(norm(h->xi_t), 1e-300)) << "stretch not tangential";
      sliding_seen += h->state == interactions::ContactState::sliding;
      ++checked;
    }
    if (step % 4 == 3) sys.rebuild();  // migration moves histories with their particles

    const auto entries = gather_entries(sys.contacts);
    if (comm_rank() == 0) {
      std::map<std::pair<double, double>, std::array<double, 7>> first;
      std::size_t mismatches = 0;
      for (const auto& e : entries) {
        auto [it, fresh] = first.emplace(std::make_pair(e[0], e[1]), e);
        if (fresh) continue;
        for (int q = 2; q < 6; ++q) mismatches += !same_bits(it->second[q], e[q]);
      }
      EXPECT_EQ(mismatches, 0u) << "copies of one contact differ between ranks at step " << step;
    }
  }
  MPI_Allreduce(MPI_IN_PLACE, &sliding_seen, 1, MPI_LONG_LONG, MPI_SUM, MPI_COMM_WORLD);
  MPI_Allreduce(MPI_IN_PLACE, &checked, 1, MPI_LONG_LONG, MPI_SUM, MPI_COMM_WORLD);
  EXPECT_GT(checked, 50) << "too few contacts to test anything";
  EXPECT_GT(sliding_seen, 0) << "no contact reached the cone: the test would not see a violation";
}

}  // namespace
}  // namespace jamflow::physics_test
