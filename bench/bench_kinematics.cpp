// Forward kinematics of every frame of 3-, 7- and 28-joint MDH serial chains, with two Eigen
// implementations of the same chains run alongside as peers (the ratio is the point): the
// straightforward one (four elementary transforms per joint from AngleAxis rotations) and one
// that builds each row's constant part once. Also the geometric Jacobian of the 28-joint
// chain's last frame, and the batched sine/cosine on its own.
//
//   build/bin/bench_kinematics [--benchmark_repetitions=5 --benchmark_report_aggregates_only=true]
//
// Every iteration takes the next posture from a precomputed ring, so that neither the
// compiler nor the branch predictor sees the same input twice in a row, and the frames are
// passed through benchmark::DoNotOptimize.
#include "manikin/kinematics.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

namespace {

using manikin::JointType;
using manikin::KinematicData;
using manikin::KinematicModel;
using manikin::MdhJoint;
using manikin::VecX;

constexpr int kRing = 256;  // postures in the ring (a power of two: the index is a mask)

// A serial chain of n revolute joints with random but fixed MDH parameters.
std::vector<MdhJoint> random_chain(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> angle(-manikin::pi, manikin::pi);
  std::uniform_real_distribution<double> length(0.0, 0.3);
  std::uniform_real_distribution<double> offset(-0.1, 0.1);
  std::vector<MdhJoint> joints(n);
  for (int j = 0; j < n; ++j) {
    MdhJoint& J = joints[j];
    // J.name left empty: the model names the rows j1, j2, ...
    J.antecedent = j - 1;
    J.type = JointType::revolute;
    J.alpha = angle(rng);
    J.d = length(rng);
    J.theta = angle(rng);
    J.r = offset(rng);
  }
  return joints;
}

std::vector<VecX> posture_ring(int dof, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> angle(-manikin::pi, manikin::pi);
  std::vector<VecX> ring(kRing, VecX(dof));
  for (VecX& q : ring)
    for (int k = 0; k < dof; ++k) q[k] = angle(rng);
  return ring;
}

// What a straightforward implementation does: per joint, the product of the four elementary
// transforms as Eigen Isometry3d objects built from AngleAxis rotations, then the product
// with the antecedent's world pose.
struct PlainEigenChain {
  struct Row {
    double alpha, d, theta, r;
    int antecedent;
  };
  std::vector<Row> rows;
  std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>> frames;

  explicit PlainEigenChain(const std::vector<MdhJoint>& joints) {
    for (const MdhJoint& J : joints) rows.push_back(Row{J.alpha, J.d, J.theta, J.r, J.antecedent});
    frames.resize(rows.size(), Eigen::Isometry3d::Identity());
  }

  void forward_kinematics(const VecX& q) {
    for (size_t j = 0; j < rows.size(); ++j) {
      const Row& row = rows[j];
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.rotate(Eigen::AngleAxisd(row.alpha, Eigen::Vector3d::UnitX()));
      T.translate(Eigen::Vector3d(row.d, 0.0, 0.0));
      T.rotate(Eigen::AngleAxisd(row.theta + q[static_cast<Eigen::Index>(j)], Eigen::Vector3d::UnitZ()));
      T.translate(Eigen::Vector3d(0.0, 0.0, row.r));
      frames[j] = row.antecedent < 0 ? T : frames[row.antecedent] * T;
    }
  }
};

// A stronger Eigen peer: the constant part Rot(x, alpha) Trans(x, d) of each row is built once,
// so a call computes only theta's sine and cosine and two Isometry products per joint.
struct PrecomputedEigenChain {
  struct Row {
    Eigen::Isometry3d fixed;
    double theta, r;
    int antecedent;
  };
  std::vector<Row, Eigen::aligned_allocator<Row>> rows;
  std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>> frames;

  explicit PrecomputedEigenChain(const std::vector<MdhJoint>& joints) {
    for (const MdhJoint& J : joints) {
      Eigen::Isometry3d F = Eigen::Isometry3d::Identity();
      F.rotate(Eigen::AngleAxisd(J.alpha, Eigen::Vector3d::UnitX()));
      F.translate(Eigen::Vector3d(J.d, 0.0, 0.0));
      rows.push_back(Row{F, J.theta, J.r, J.antecedent});
    }
    frames.resize(rows.size(), Eigen::Isometry3d::Identity());
  }

  void forward_kinematics(const VecX& q) {
    for (size_t j = 0; j < rows.size(); ++j) {
      const Row& row = rows[j];
      const double th = row.theta + q[static_cast<Eigen::Index>(j)];
      const double c = std::cos(th), s = std::sin(th);
      Eigen::Isometry3d V = Eigen::Isometry3d::Identity();
      V.linear() << c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0;
      V.translation() << 0.0, 0.0, row.r;
      frames[j] = (row.antecedent < 0 ? row.fixed : frames[row.antecedent] * row.fixed) * V;
    }
  }
};

constexpr unsigned kChainSeed = 20240611u;
constexpr unsigned kPostureSeed = 7u;

// The peers must compute the same frames as forward_kinematics (or the ratio means nothing).
template <class Chain>
bool agrees_with_ours(Chain& chain, const std::vector<MdhJoint>& joints, const std::vector<VecX>& ring) {
  const KinematicModel model(joints);
  KinematicData data(model);
  for (const VecX& q : ring) {
    manikin::forward_kinematics(model, data, q);
    chain.forward_kinematics(q);
    for (size_t j = 0; j < joints.size(); ++j)
      if (!data.frames[j].R.isApprox(chain.frames[j].linear(), 1e-9) ||
          (data.frames[j].p - chain.frames[j].translation()).norm() > 1e-9)
        return false;
  }
  return true;
}

void BM_ForwardKinematics(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const KinematicModel model(random_chain(n, kChainSeed + n));
  KinematicData data(model);
  const std::vector<VecX> ring = posture_ring(n, kPostureSeed + n);
  unsigned i = 0;
  for (auto _ : state) {
    manikin::forward_kinematics(model, data, ring[i++ & (kRing - 1)]);
    benchmark::DoNotOptimize(data.frames.data());
    benchmark::ClobberMemory();
  }
  state.counters["frames"] = n;
}

// The same timing loop for each Eigen peer, after checking it computes our frames.
template <typename Chain>
void time_peer_chain(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const std::vector<MdhJoint> joints = random_chain(n, kChainSeed + n);
  Chain chain(joints);
  const std::vector<VecX> ring = posture_ring(n, kPostureSeed + n);
  if (!agrees_with_ours(chain, joints, ring)) {
    state.SkipWithError("the Eigen peer computes different frames");
    return;
  }
  unsigned i = 0;
  for (auto _ : state) {
    chain.forward_kinematics(ring[i++ & (kRing - 1)]);
    benchmark::DoNotOptimize(chain.frames.data());
    benchmark::ClobberMemory();
  }
  state.counters["frames"] = n;
}

void BM_ForwardKinematicsPlainEigen(benchmark::State& state) { time_peer_chain<PlainEigenChain>(state); }
void BM_ForwardKinematicsPrecomputedEigen(benchmark::State& state) { time_peer_chain<PrecomputedEigenChain>(state); }

// Jacobian alone: the frames of every ring posture are computed beforehand, so only
// frame_jacobian is timed.
void BM_Jacobian28(benchmark::State& state) {
  constexpr int n = 28;
  const KinematicModel model(random_chain(n, kChainSeed + n));
  const std::vector<VecX> ring = posture_ring(n, kPostureSeed + n);
  std::vector<KinematicData> frames(kRing, KinematicData(model));
  for (int k = 0; k < kRing; ++k) manikin::forward_kinematics(model, frames[k], ring[k]);
  manikin::MatX J(6, n);
  unsigned i = 0;
  for (auto _ : state) {
    manikin::frame_jacobian(model, frames[i++ & (kRing - 1)], n - 1, J);
    benchmark::DoNotOptimize(J.data());
    benchmark::ClobberMemory();
  }
}

// Forward kinematics and then the Jacobian of the last frame, as a solver's inner loop does.
void BM_ForwardKinematicsAndJacobian28(benchmark::State& state) {
  constexpr int n = 28;
  const KinematicModel model(random_chain(n, kChainSeed + n));
  KinematicData data(model);
  const std::vector<VecX> ring = posture_ring(n, kPostureSeed + n);
  manikin::MatX J(6, n);
  unsigned i = 0;
  for (auto _ : state) {
    manikin::forward_kinematics(model, data, ring[i++ & (kRing - 1)]);
    manikin::frame_jacobian(model, data, n - 1, J);
    benchmark::DoNotOptimize(J.data());
    benchmark::ClobberMemory();
  }
}

// The batched sine/cosine alone, 28 angles (the share of trigonometry in the FK above).
void BM_SincosBatch28(benchmark::State& state) {
  const std::vector<VecX> ring = posture_ring(28, kPostureSeed);
  double s[28], c[28];
  unsigned i = 0;
  for (auto _ : state) {
    manikin::sincos_batch(ring[i++ & (kRing - 1)].data(), s, c, 28);
    benchmark::DoNotOptimize(s);
    benchmark::DoNotOptimize(c);
    benchmark::ClobberMemory();
  }
}

}  // namespace

BENCHMARK(BM_ForwardKinematics)->Arg(3)->Arg(7)->Arg(28);
BENCHMARK(BM_ForwardKinematicsPlainEigen)->Arg(3)->Arg(7)->Arg(28);
BENCHMARK(BM_ForwardKinematicsPrecomputedEigen)->Arg(3)->Arg(7)->Arg(28);
BENCHMARK(BM_Jacobian28);
BENCHMARK(BM_ForwardKinematicsAndJacobian28);
BENCHMARK(BM_SincosBatch28);

BENCHMARK_MAIN();
