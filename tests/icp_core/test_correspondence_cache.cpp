// Registration keeps each source point's last kd-tree candidates and skips the search while
// the triangle inequality proves the nearest neighbour unchanged (icp_config.hpp,
// cached_candidates). Oracle: the same point-to-point ICP written out with brute-force
// nearest neighbours, which must give the same transform and pairs, iteration by iteration.
#include <gtest/gtest.h>

#include <cstddef>
#include <limits>
#include <random>
#include <vector>

#include "sextant/icp/closed_form_alignment.hpp"
#include "sextant/icp/registration.hpp"
#include "synthetic_clouds.hpp"

namespace sextant::icp {
namespace {

struct Reference {
  Isometry<3> transform = Isometry<3>::Identity();
  int iterations = 0;
  std::size_t last_pairs = 0;
};

// The loop of Registration<3>::align() for point-to-point without kernel, same arithmetic,
// every correspondence by brute force (strictly inside the gate, first index on ties), with
// the coarse-to-fine rule of icp_config.hpp: every coarse_stride-th point until a step is below
// coarse_translation and coarse_rotation, no convergence test before that.
Reference brute_force_icp(const std::vector<Vec<3>>& target, const std::vector<Vec<3>>& source,
                          const IcpConfig& c) {
  Reference out;
  Isometry<3> t = Isometry<3>::Identity();
  const double gate2 = c.max_correspondence_distance * c.max_correspondence_distance;
  bool coarse = c.coarse_stride > 1;
  for (int it = 0; it < c.max_iterations; ++it) {
    ClosedFormAlignment<3> acc;
    for (std::size_t i = 0; i < source.size(); i += coarse ? c.coarse_stride : 1) {
      const Vec<3> p = t * source[i];
      double best = gate2;
      std::size_t j = target.size();
      for (std::size_t k = 0; k < target.size(); ++k) {
        const double d2 = (target[k] - p).squaredNorm();
        if (d2 < best) {
          best = d2;
          j = k;
        }
      }
      if (j < target.size()) acc.add(p, target[j], 1.0);
    }
    Isometry<3> step;
    if (acc.count() < c.min_correspondences || !acc.solve(step)) break;
    out.last_pairs = acc.count();
    t = orthonormalized<3>(Isometry<3>(step * t));
    out.iterations = it + 1;
    if (coarse) {
      coarse = !(step.translation().norm() < c.coarse_translation &&
                 rotation_angle<3>(step.linear()) < c.coarse_rotation);
      continue;
    }
    if (step.translation().norm() < c.translation_epsilon &&
        rotation_angle<3>(step.linear()) < c.rotation_epsilon)
      break;
  }
  out.transform = t;
  return out;
}

// A seeded scene and a second scan of it moved far enough (0.3 m, 0.25 rad) that early
// iterations must search again and late ones reuse their candidates; some source points stay
// outside the gate of scene_config().
struct MovedScene {
  std::vector<Vec<3>> target, source;
};

MovedScene moved_scene(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  MovedScene m;
  m.target = test::scene_3d(1200, rng);
  const Isometry<3> motion = test::random_motion<3>(rng, 0.3, 0.25);
  for (const auto& p : test::scene_3d(600, rng)) m.source.push_back(motion * p);
  return m;
}

IcpConfig scene_config() {
  IcpConfig c;
  c.max_points = 2000;
  c.max_correspondence_distance = 0.25;
  c.max_iterations = 60;
  return c;
}

void check_against_brute_force(std::uint64_t seed, std::size_t candidates,
                               std::size_t coarse_stride = 1) {
  const MovedScene scene = moved_scene(seed);
  const auto& target = scene.target;
  const auto& source = scene.source;
  IcpConfig c = scene_config();
  c.detect_degeneracy = false;
  c.cached_candidates = candidates;
  c.coarse_stride = coarse_stride;
  Registration<3> reg(c);
  ASSERT_EQ(reg.set_target(target), RegistrationStatus::kOk);
  const auto r = reg.align(source, Isometry<3>::Identity());
  ASSERT_EQ(r.status, RegistrationStatus::kOk);
  const Reference ref = brute_force_icp(target, source, c);
  EXPECT_EQ(r.iterations, ref.iterations) << "seed " << seed;
  EXPECT_LT((r.transform.matrix() - ref.transform.matrix()).cwiseAbs().maxCoeff(), 1e-9)
      << "seed " << seed;
  // evaluate() re-matches at the final transform, one step after the last iteration's pairs.
  EXPECT_NEAR(static_cast<double>(r.correspondences), static_cast<double>(ref.last_pairs), 3.0);
  EXPECT_LT(r.correspondences, source.size());  // the gate did reject pairs
}

TEST(IcpCorrespondenceCache, MatchesBruteForceIcpWithTwoCandidates) {
  for (std::uint64_t seed : {21u, 22u, 23u}) check_against_brute_force(seed, 2);
}

TEST(IcpCorrespondenceCache, MatchesBruteForceIcpWithManyCandidates) {
  for (std::uint64_t seed : {21u, 24u}) check_against_brute_force(seed, 12);
}

// Coarse-to-fine: the caches of the points skipped in the coarse stage start empty in the fine
// stage, and the fine stage must still match the oracle's schedule iteration by iteration.
TEST(IcpCorrespondenceCache, CoarseToFineMatchesBruteForceSchedule) {
  for (std::uint64_t seed : {21u, 22u, 25u}) check_against_brute_force(seed, 2, 4);
}

// ... and it lands where the full-cloud iteration lands.
TEST(IcpCorrespondenceCache, CoarseToFineReachesTheFullCloudAnswer) {
  const MovedScene scene = moved_scene(26);
  IcpConfig c = scene_config();
  c.translation_epsilon = c.rotation_epsilon = 1e-9;
  Registration<3> full(c);
  c.coarse_stride = 4;
  Registration<3> coarse(c);
  ASSERT_EQ(full.set_target(scene.target), RegistrationStatus::kOk);
  ASSERT_EQ(coarse.set_target(scene.target), RegistrationStatus::kOk);
  const auto a = full.align(scene.source, Isometry<3>::Identity());
  const auto b = coarse.align(scene.source, Isometry<3>::Identity());
  ASSERT_TRUE(a.converged);
  ASSERT_TRUE(b.converged);
  EXPECT_LT((a.transform.matrix() - b.transform.matrix()).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_EQ(a.correspondences, b.correspondences);
}

}  // namespace
}  // namespace sextant::icp
