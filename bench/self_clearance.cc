// self_clearance: how near each arm body can come to each body fixed on the Servicer's bus, over the
// whole joint box, to decide which arm-Servicer pairs the scenario must check. The two bodies move
// together with the base, so their distance depends on the joint angles only: a pair whose least
// distance over the box stays well above zero can never be violated in any manoeuvre and needs no
// rows. The least distance is searched by seeded random samples inside the joint range (a fraction of
// each joint's limits) followed by a coordinate-descent refinement of the best samples. Collisions
// between neighbouring arm links are not the question here (the arm's own design keeps them apart).
// Prints a table; asserts nothing.
//
//   build/bin/self_clearance [--scenario F (scenarios/reference/scenario.yaml)] [--samples N (200000)]
//                            [--range-fraction F (1.0: the stabilisation range)] [--seed S (1)]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "bench/bench_util.h"
#include "planner/collision/collision_world.h"
#include "planner/model/scenario.h"

using namespace spingrasp;

namespace {

struct Options {
  std::string scenario = "scenarios/reference/scenario.yaml";
  int samples = 200000;
  double range_fraction = 1.0;
  unsigned seed = 1;
};

[[noreturn]] void Usage(const std::string& why) {
  std::fprintf(stderr,
               "self_clearance: %s\nusage: self_clearance [--scenario F] [--samples N] [--range-fraction F] "
               "[--seed S]\n",
               why.c_str());
  std::exit(2);
}

Options Parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") Usage("the least distance of every arm body to every bus-fixed body over the joint box");
    if (i + 1 >= argc) Usage(a + " needs a value");
    const std::string v = argv[++i];
    char* end = nullptr;
    if (a == "--scenario") {
      o.scenario = v;
    } else if (a == "--samples") {
      const long n = std::strtol(v.c_str(), &end, 10);
      if (*end != '\0' || n < 1 || n > 100000000) Usage("--samples must be a positive integer, got '" + v + "'");
      o.samples = static_cast<int>(n);
    } else if (a == "--range-fraction") {
      o.range_fraction = std::strtod(v.c_str(), &end);
      if (*end != '\0' || !(o.range_fraction > 0.0 && o.range_fraction <= 1.0))
        Usage("--range-fraction must be in (0, 1], got '" + v + "'");
    } else if (a == "--seed") {
      const long s = std::strtol(v.c_str(), &end, 10);
      if (*end != '\0' || s < 0) Usage("--seed must be a non-negative integer, got '" + v + "'");
      o.seed = static_cast<unsigned>(s);
    } else {
      Usage("unknown option " + a);
    }
  }
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = Parse(argc, argv);
  const Scenario s = LoadScenario(o.scenario);
  const CollisionWorld world(s);
  const MultibodyModel& model = s.robot;
  const int n = model.num_joints();

  // The joint box: the range fraction about each joint's mid-range, as the planner's range rows use it.
  const Eigen::VectorXd lo = model.LowerLimits(), hi = model.UpperLimits();
  const Eigen::VectorXd mid = 0.5 * (lo + hi), half = 0.5 * o.range_fraction * (hi - lo);

  std::vector<int> arm, bus;
  for (int i = 0; i < world.num_bodies(); ++i) {
    const CollisionBody& b = world.body(i);
    if (b.on_target) continue;
    (b.robot_body == 0 ? bus : arm).push_back(i);
  }
  struct Pair {
    int arm, bus;
    double least = INFINITY;
    Eigen::VectorXd at;
  };
  std::vector<Pair> pairs;
  for (int a : arm)
    for (int b : bus) pairs.push_back({a, b, INFINITY, mid});

  MultibodyData<double> data(model);
  auto distance = [&](const Pair& p, const Eigen::VectorXd& theta) {
    ForwardKinematics(model, data, Posed::Identity(), theta);
    const CollisionBody& a = world.body(p.arm);
    const CollisionBody& b = world.body(p.bus);
    return world.BodyDistance(p.arm, data.X_O[a.robot_body] * a.X_BG, p.bus, data.X_O[b.robot_body] * b.X_BG).distance;
  };

  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Eigen::VectorXd theta(n);
  for (int k = 0; k < o.samples; ++k) {
    for (int j = 0; j < n; ++j) theta(j) = mid(j) + half(j) * unit(rng);
    ForwardKinematics(model, data, Posed::Identity(), theta);
    for (Pair& p : pairs) {
      const CollisionBody& a = world.body(p.arm);
      const CollisionBody& b = world.body(p.bus);
      const double d =
          world.BodyDistance(p.arm, data.X_O[a.robot_body] * a.X_BG, p.bus, data.X_O[b.robot_body] * b.X_BG).distance;
      if (d < p.least) {
        p.least = d;
        p.at = theta;
      }
    }
  }
  // Refine each pair's best sample by coordinate descent inside the box (steps halving from 0.2 rad).
  for (Pair& p : pairs) {
    for (double step = 0.2; step > 1e-4; step *= 0.5) {
      bool improved = true;
      while (improved) {
        improved = false;
        for (int j = 0; j < n; ++j)
          for (double sign : {-1.0, 1.0}) {
            Eigen::VectorXd t = p.at;
            t(j) = std::clamp(t(j) + sign * step, mid(j) - half(j), mid(j) + half(j));
            const double d = distance(p, t);
            if (d < p.least - 1e-12) {
              p.least = d;
              p.at = t;
              improved = true;
            }
          }
      }
    }
  }

  bench::PrintMachine("self_clearance");
  std::printf("# %s, %d samples (seed %u) in %.0f%% of each joint's range, then coordinate descent\n",
              o.scenario.c_str(), o.samples, o.seed, 100.0 * o.range_fraction);
  std::printf("| arm body | bus body | least distance [m] | checked pair | at joint angles [deg] |\n|---|---|---|---|---|\n");
  for (const Pair& p : pairs) {
    bool checked = false;
    for (const CollisionPair& c : world.pairs())
      if ((c.a == p.arm && c.b == p.bus) || (c.a == p.bus && c.b == p.arm)) checked = true;
    std::string angles;
    for (int j = 0; j < n; ++j) angles += (j ? " " : "") + std::to_string(static_cast<int>(std::lround(p.at(j) * 180.0 / M_PI)));
    std::printf("| %s | %s | %.3f | %s | %s |\n", world.body(p.arm).name.c_str(), world.body(p.bus).name.c_str(), p.least,
                checked ? "yes" : "no", angles.c_str());
  }
  return 0;
}
