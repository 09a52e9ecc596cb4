// Pinocchio C++ counterpart of task_space_control's `cargo bench --bench dynamics`.
//
// Usage: bench <path/to/ur5.urdf> [frame=ee_link]
// Prints one JSON object {"operation": ns_per_call, ...} on stdout; the
// variants tried for each operation (and which one was kept) go to stderr.
//
// Method, as in the Rust benches: 1000 seeded random states (q, v, a, tau) are
// prepared beforehand; every call takes the next state in turn. Each operation
// is warmed up, then timed in kBatches batches of about kBatchSeconds each
// (batches of all operations interleaved); the figure reported is the median
// over batches of (batch time / calls).
// A checksum of the outputs is accumulated into a volatile sink so that no call
// can be optimised away.
//
// The algorithms are compiled from Pinocchio's headers in this translation unit
// (no PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION), so they get the same compiler
// flags as this file. Only URDF parsing uses the prebuilt libraries.
//
// Where Pinocchio offers several honest ways to produce what the Rust bench
// produces, every one is timed and the fastest is reported:
//   fk_frame_jacobian  A: computeFrameJacobian(q, frame, LWA, J)   (FK inside)
//                      B: computeJointJacobians(q) + getFrameJacobian(LWA)
//   jdot_qdot          forwardKinematics(q, v, 0) + getFrameClassicalAcceleration(LWA)
//   crba               crba(q) in LOCAL and in WORLD convention, lower triangle
//                      filled from the upper one in both (the Rust M is full)
//   rnea               rnea(q, v, a)
//   aba                aba(q, v, tau) in LOCAL and in WORLD convention
//   nle                nonLinearEffects(q, v)
//   gravity            computeGeneralizedGravity(q)
//   all_terms          everything a 6D inverse-dynamics controller needs per tick:
//                      frame LWA Jacobian, J̇q̇, symmetric M, h = nle.
//                      A: forwardKinematics(q, v, 0) + computeJointJacobians()
//                         + getFrameJacobian(LWA) + getFrameClassicalAcceleration(LWA)
//                         + crba(q) (+ lower triangle) + nonLinearEffects(q, v)
//                      B: computeAllTerms(q, v) (M, nle, J, oMi, v and the a = 0
//                         accelerations in one pass) + getFrameJacobian(LWA)
//                         + getFrameClassicalAcceleration(LWA) + lower triangle

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <map>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "pinocchio/algorithm/aba.hpp"
#include "pinocchio/algorithm/compute-all-terms.hpp"
#include "pinocchio/algorithm/crba.hpp"
#include "pinocchio/algorithm/frames.hpp"
#include "pinocchio/algorithm/jacobian.hpp"
#include "pinocchio/algorithm/kinematics.hpp"
#include "pinocchio/algorithm/rnea.hpp"
#include "pinocchio/multibody.hpp"
#include "pinocchio/parsers/urdf.hpp"

namespace pin = pinocchio;

namespace {

constexpr int kStates = 1000;
constexpr int kBatches = 21;
constexpr double kBatchSeconds = 0.02;
constexpr double kWarmupSeconds = 0.05;

volatile double g_sink = 0.0;

struct State {
  Eigen::VectorXd q, v, a, tau;
};

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

using Op = std::function<double(const State &)>;

// One timed operation: cycles through the prepared states.
struct Timer {
  const std::vector<State> *states;
  Op op;
  std::size_t k = 0;
  long calls_per_batch = 100;
  std::vector<double> ns;  // ns per call, one entry per batch

  double run(long n) {
    double acc = 0.0;
    for (long i = 0; i < n; ++i) {
      acc += op((*states)[k]);
      k = (k + 1 == states->size()) ? 0 : k + 1;
    }
    return acc;
  }
  // Warm up, then size a batch to last about kBatchSeconds.
  void calibrate() {
    long calls = 0;
    double acc = 0.0;
    const auto t0 = Clock::now();
    while (seconds_since(t0) < kWarmupSeconds) {
      acc += run(100);
      calls += 100;
    }
    g_sink = g_sink + acc;
    calls_per_batch = std::max<long>(100, long(kBatchSeconds * double(calls) / kWarmupSeconds));
  }
  void batch() {
    const auto t0 = Clock::now();
    const double acc = run(calls_per_batch);
    ns.push_back(seconds_since(t0) * 1e9 / double(calls_per_batch));
    g_sink = g_sink + acc;
  }
  double median() const {
    std::vector<double> s = ns;
    std::sort(s.begin(), s.end());
    return s[s.size() / 2];
  }
  double min() const { return *std::min_element(ns.begin(), ns.end()); }
};

void symmetrize(Eigen::MatrixXd &M) {
  M.triangularView<Eigen::StrictlyLower>() = M.transpose().triangularView<Eigen::StrictlyLower>();
}

double uniform(std::mt19937_64 &rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

}  // namespace

int main(int argc, char **argv) {
  if (argc < 2) {
    std::cerr << "usage: " << argv[0] << " <ur5.urdf> [frame=ee_link]\n";
    return 2;
  }
  const std::string urdf = argv[1];
  const std::string frame = argc > 2 ? argv[2] : "ee_link";

  pin::Model model;
  pin::urdf::buildModel(urdf, model);
  model.gravity = pin::Motion(Eigen::Vector3d(0.0, 0.0, -9.81), Eigen::Vector3d::Zero());
  pin::Data data(model);
  if (!model.existFrame(frame)) {
    std::cerr << "frame " << frame << " not in " << urdf << "\n";
    return 2;
  }
  const pin::FrameIndex fid = model.getFrameId(frame);
  const int nv = model.nv;
  if (model.nq != nv) {
    std::cerr << "expects 1-dof joints only (nq == nv)\n";
    return 2;
  }

  // Seeded random states, same ranges as the Python fixtures.
  std::mt19937_64 rng(20240917);
  std::vector<State> states(kStates);
  for (State &s : states) {
    s.q.resize(nv);
    s.v.resize(nv);
    s.a.resize(nv);
    s.tau.resize(nv);
    for (int i = 0; i < nv; ++i) {
      const double lo = std::max(-M_PI, model.lowerPositionLimit[i]);
      const double hi = std::min(M_PI, model.upperPositionLimit[i]);
      s.q[i] = uniform(rng, lo, hi);
      s.v[i] = uniform(rng, -2.0, 2.0);
      s.a[i] = uniform(rng, -5.0, 5.0);
      s.tau[i] = uniform(rng, -20.0, 20.0);
    }
  }
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(nv);
  pin::Data::Matrix6x J = pin::Data::Matrix6x::Zero(6, nv);

  // name -> list of (variant, op); the fastest variant is reported.
  std::vector<std::pair<std::string, std::vector<std::pair<std::string, Op>>>> ops;

  ops.push_back({"fk_frame_jacobian",
                 {{"computeFrameJacobian",
                   [&](const State &s) {
                     // For a serial arm ending at the frame every column is in its
                     // support, so J need not be zeroed again between calls.
                     pin::computeFrameJacobian(model, data, s.q, fid, pin::LOCAL_WORLD_ALIGNED, J);
                     return J(0, 0) + J(5, nv - 1);
                   }},
                  {"computeJointJacobians+getFrameJacobian", [&](const State &s) {
                     pin::computeJointJacobians(model, data, s.q);
                     pin::getFrameJacobian(model, data, fid, pin::LOCAL_WORLD_ALIGNED, J);
                     return J(0, 0) + J(5, nv - 1);
                   }}}});

  ops.push_back({"jdot_qdot",
                 {{"forwardKinematics(q,v,0)+getFrameClassicalAcceleration", [&](const State &s) {
                     pin::forwardKinematics(model, data, s.q, s.v, zero);
                     const pin::Motion acc =
                       pin::getFrameClassicalAcceleration(model, data, fid, pin::LOCAL_WORLD_ALIGNED);
                     return acc.linear()[0] + acc.angular()[2];
                   }}}});

  ops.push_back({"crba",
                 {{"crba LOCAL",
                   [&](const State &s) {
                     pin::crba(model, data, s.q, pin::Convention::LOCAL);
                     symmetrize(data.M);
                     return data.M(nv - 1, 0);
                   }},
                  {"crba WORLD", [&](const State &s) {
                     pin::crba(model, data, s.q, pin::Convention::WORLD);
                     symmetrize(data.M);
                     return data.M(nv - 1, 0);
                   }}}});

  ops.push_back({"rnea", {{"rnea", [&](const State &s) {
                             return pin::rnea(model, data, s.q, s.v, s.a)[0];
                           }}}});

  ops.push_back({"aba",
                 {{"aba LOCAL",
                   [&](const State &s) {
                     return pin::aba(model, data, s.q, s.v, s.tau, pin::Convention::LOCAL)[0];
                   }},
                  {"aba WORLD", [&](const State &s) {
                     return pin::aba(model, data, s.q, s.v, s.tau, pin::Convention::WORLD)[0];
                   }}}});

  ops.push_back({"nle", {{"nonLinearEffects", [&](const State &s) {
                            return pin::nonLinearEffects(model, data, s.q, s.v)[0];
                          }}}});

  ops.push_back({"gravity", {{"computeGeneralizedGravity", [&](const State &s) {
                                return pin::computeGeneralizedGravity(model, data, s.q)[1];
                              }}}});

  ops.push_back(
    {"all_terms",
     {{"fk(q,v,0)+computeJointJacobians+getFrameJacobian+getFrameClassicalAcceleration+crba+nle",
       [&](const State &s) {
         pin::forwardKinematics(model, data, s.q, s.v, zero);
         pin::computeJointJacobians(model, data);
         pin::getFrameJacobian(model, data, fid, pin::LOCAL_WORLD_ALIGNED, J);
         const pin::Motion acc =
           pin::getFrameClassicalAcceleration(model, data, fid, pin::LOCAL_WORLD_ALIGNED);
         pin::crba(model, data, s.q);
         symmetrize(data.M);
         pin::nonLinearEffects(model, data, s.q, s.v);
         return J(0, 0) + acc.linear()[0] + data.M(nv - 1, 0) + data.nle[0];
       }},
      {"computeAllTerms+getFrameJacobian+getFrameClassicalAcceleration", [&](const State &s) {
         pin::computeAllTerms(model, data, s.q, s.v);
         pin::getFrameJacobian(model, data, fid, pin::LOCAL_WORLD_ALIGNED, J);
         const pin::Motion acc =
           pin::getFrameClassicalAcceleration(model, data, fid, pin::LOCAL_WORLD_ALIGNED);
         symmetrize(data.M);
         return J(0, 0) + acc.linear()[0] + data.M(nv - 1, 0) + data.nle[0];
       }}}});

  // Sanity: both all_terms variants must agree (J, J̇q̇, M, h) on one state.
  {
    const State &s = states[0];
    ops.back().second[0].second(s);
    const Eigen::MatrixXd J_a = J, M_a = data.M;
    const Eigen::VectorXd h_a = data.nle;
    const pin::Motion acc_a =
      pin::getFrameClassicalAcceleration(model, data, fid, pin::LOCAL_WORLD_ALIGNED);
    ops.back().second[1].second(s);
    const pin::Motion acc_b =
      pin::getFrameClassicalAcceleration(model, data, fid, pin::LOCAL_WORLD_ALIGNED);
    const double err = (J_a - J).norm() + (M_a - data.M).norm() + (h_a - data.nle).norm() +
                       (acc_a.toVector() - acc_b.toVector()).norm();
    if (!(err < 1e-9)) {
      std::cerr << "all_terms variants disagree: " << err << "\n";
      return 1;
    }
  }

  // Sanity: rnea(q, v, a) == M a + nle and aba inverts it.
  {
    const State &s = states[1];
    pin::crba(model, data, s.q);
    symmetrize(data.M);
    const Eigen::MatrixXd M = data.M;
    const Eigen::VectorXd h = pin::nonLinearEffects(model, data, s.q, s.v);
    const Eigen::VectorXd tau = pin::rnea(model, data, s.q, s.v, s.a);
    const Eigen::VectorXd ddq = pin::aba(model, data, s.q, s.v, tau, pin::Convention::WORLD);
    const double err = (M * s.a + h - tau).norm() + (ddq - s.a).norm();
    if (!(err < 1e-8)) {
      std::cerr << "rnea / crba / nle / aba disagree: " << err << "\n";
      return 1;
    }
  }
  // Printed so a wrong build or URDF shows (UR5 ee_link at q = 0: 0.81725 0.19145 -0.005491).
  pin::framesForwardKinematics(model, data, Eigen::VectorXd::Zero(nv));
  std::cerr << "frame " << frame << " at q = 0: " << data.oMf[fid].translation().transpose() << "\n";

  std::cerr << "Pinocchio " << PINOCCHIO_VERSION << ", " << urdf << ", frame " << frame
            << ", nv = " << nv << ", " << kStates << " states, median of " << kBatches
            << " batches\n";
  // Batches are interleaved round-robin over every variant, so that a load
  // spike on a shared machine spreads over all operations instead of one.
  std::vector<std::vector<Timer>> timers;
  for (const auto &entry : ops) {
    timers.emplace_back();
    for (const auto &variant : entry.second) {
      timers.back().push_back(Timer{&states, variant.second});
      timers.back().back().calibrate();
    }
  }
  for (int b = 0; b < kBatches; ++b)
    for (auto &group : timers)
      for (Timer &t : group) t.batch();

  std::string json = "{";
  for (std::size_t e = 0; e < ops.size(); ++e) {
    const auto &entry = ops[e];
    double best = 0.0;
    std::string best_name;
    for (std::size_t i = 0; i < entry.second.size(); ++i) {
      const Timer &t = timers[e][i];
      const double ns = t.median();
      std::fprintf(stderr, "  %-18s %9.1f ns (min %8.1f)  %s\n", entry.first.c_str(), ns, t.min(),
                   entry.second[i].first.c_str());
      if (best_name.empty() || ns < best) {
        best = ns;
        best_name = entry.second[i].first;
      }
    }
    if (entry.second.size() > 1)
      std::fprintf(stderr, "  %-18s -> kept: %s\n", entry.first.c_str(), best_name.c_str());
    char buf[128];
    std::snprintf(buf, sizeof buf, "%s\"%s\": %.1f", json.size() > 1 ? ", " : "", entry.first.c_str(),
                  best);
    json += buf;
  }
  json += "}";
  std::cout << json << std::endl;
  return 0;
}
