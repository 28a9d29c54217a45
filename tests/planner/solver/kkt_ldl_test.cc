// Tests of KktLdl (planner/solver/kkt_ldl.h) through MA27's calling convention, as Ipopt calls it, on
// matrices whose inertia and solutions are checked by an independent route (Eigen's symmetric
// eigensolver and dense LU on the assembled matrix): Ipopt-shaped KKT systems (variables, slacks,
// inequality and equality multipliers; pivots that must be deferred to the dense tail), a dense
// indefinite matrix, zero diagonals that need 2x2 pivots, duplicates summed, a singular matrix, an
// index out of range, and workspaces too small. Then SolveNlp with it on a constrained problem,
// checked by its own KKT conditions and against MUMPS.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "planner/solver/kkt_ldl.h"
#include "planner/solver/solver.h"

namespace spingrasp {
namespace {

// A symmetric matrix as Ipopt hands it over: one triangle, 1-based, in any order, duplicates allowed.
struct Coo {
  int n = 0;
  std::vector<int> irn, icn;
  std::vector<double> a;
  void Add(int i, int j, double v) {  // 0-based, either triangle
    irn.push_back(std::max(i, j) + 1);
    icn.push_back(std::min(i, j) + 1);
    a.push_back(v);
  }
  Eigen::MatrixXd Dense() const {
    Eigen::MatrixXd m = Eigen::MatrixXd::Zero(n, n);
    for (size_t k = 0; k < a.size(); ++k) {
      const int i = irn[k] - 1, j = icn[k] - 1;
      m(i, j) += a[k];
      if (i != j) m(j, i) += a[k];
    }
    return m;
  }
};

// One analysis and factorisation the way Ipopt's Ma27TSolverInterface does them (its workspace
// factors of 5 on the advised sizes, more on -3 / -4), then solves.
struct Factored {
  int n = 0, nz = 0, flag = 0, negative = 0, maxfrt = 0, nsteps = 0, liw = 0, la = 0, retries = 0;
  std::vector<int> iw, ikeep, icntl = std::vector<int>(30);
  std::vector<double> a, cntl = std::vector<double>(5);
  const Coo* m = nullptr;

  explicit Factored(const Coo& coo, double pivtol = 1e-8, double size_factor = 5.0) : m(&coo) {
    n = coo.n;
    nz = static_cast<int>(coo.a.size());
    kkt_ldl::Initialise(icntl.data(), cntl.data());
    cntl[0] = pivtol;
    ikeep.resize(3 * n);
    std::vector<int> iw1(2 * n), info(20);
    liw = 2 * (2 * nz + 3 * n + 1);
    iw.resize(liw);
    int iflag = 0;
    double ops = 0;
    kkt_ldl::Analyse(&n, &nz, coo.irn.data(), coo.icn.data(), iw.data(), &liw, ikeep.data(), iw1.data(), &nsteps,
                     &iflag, icntl.data(), cntl.data(), info.data(), &ops);
    flag = info[0];
    if (flag != 0) return;
    liw = static_cast<int>(size_factor * info[5]);
    la = std::max(nz, static_cast<int>(size_factor * info[4]));
    for (;;) {
      iw.assign(liw, 0);
      a.assign(la, 0.0);
      std::copy(coo.a.begin(), coo.a.end(), a.begin());
      kkt_ldl::Factorise(&n, &nz, coo.irn.data(), coo.icn.data(), a.data(), &la, iw.data(), &liw, ikeep.data(),
                         &nsteps, &maxfrt, iw1.data(), icntl.data(), cntl.data(), info.data());
      flag = info[0];
      negative = info[14];
      if (flag == -3) liw = 2 * info[1];
      else if (flag == -4) la = 2 * info[1];
      else break;
      ++retries;
    }
  }
  Eigen::VectorXd Solve(const Eigen::VectorXd& b) {
    Eigen::VectorXd x = b;
    std::vector<double> w(std::max(1, maxfrt));
    std::vector<int> iw1(std::max(1, nsteps));
    kkt_ldl::Solve(&n, a.data(), &la, iw.data(), &liw, w.data(), &maxfrt, x.data(), iw1.data(), &nsteps,
                   icntl.data(), cntl.data());
    return x;
  }
};

int NegativeEigenvalues(const Eigen::MatrixXd& m) {
  const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(m).eigenvalues();
  return static_cast<int>((ev.array() < 0).count());
}

// Ipopt's augmented system: [W + Sx, 0, Jc', Jd'; 0, Sd, 0, -I; Jc, 0, -dc, 0; Jd, -I, 0, -dc] with
// W + Sx diagonal positive (L-BFGS hands the low-rank part to its own solver), nx variables, ne
// equality rows and ni inequality rows that each touch `touch` variables. `active` inequalities get
// a huge slack barrier term (their multiplier's pivot fails the threshold test and is deferred), the
// last `inactive` ones a tiny one (the slack's 1x1 pivot fails; slack and multiplier pass as a 2x2).
Coo IpoptKkt(std::mt19937& rng, int nx, int ne, int ni, int touch, int active, double dc, int inactive = 0) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), pos(0.1, 10.0);
  std::uniform_int_distribution<int> var(0, nx - 1);
  Coo m;
  m.n = nx + ni + ne + ni;
  const int slack0 = nx, eq0 = nx + ni, ineq0 = nx + ni + ne;
  for (int i = 0; i < nx; ++i) m.Add(i, i, pos(rng));
  for (int i = 0; i < ni; ++i)
    m.Add(slack0 + i, slack0 + i, i < active ? 1e9 * pos(rng) : i >= ni - inactive ? 1e-9 * pos(rng) : pos(rng));
  auto row = [&](int r) {
    for (int k = 0; k < touch; ++k) m.Add(r, var(rng), u(rng));  // repeats are duplicates, summed
  };
  for (int e = 0; e < ne; ++e) {
    row(eq0 + e);
    if (dc != 0) m.Add(eq0 + e, eq0 + e, -dc);
  }
  for (int i = 0; i < ni; ++i) {
    row(ineq0 + i);
    m.Add(ineq0 + i, slack0 + i, -1.0);
    m.Add(ineq0 + i, ineq0 + i, -dc);  // an explicit zero when dc = 0, as Ipopt passes it
  }
  std::shuffle(m.irn.begin(), m.irn.end(), std::mt19937(7));  // order must not matter: permute all three alike
  std::shuffle(m.icn.begin(), m.icn.end(), std::mt19937(7));
  std::shuffle(m.a.begin(), m.a.end(), std::mt19937(7));
  return m;
}

double RelativeResidual(const Eigen::MatrixXd& m, const Eigen::VectorXd& x, const Eigen::VectorXd& b) {
  return (m * x - b).norm() / (m.norm() * x.norm() + b.norm());
}

TEST(KktLdl, IpoptShapedSystemsHaveTheEigensolversInertiaAndSolveToRoundOff) {
  std::mt19937 rng(11);
  int cases = 0, deferred_cases = 0;
  for (int nx : {3, 14, 16})
    for (int ne : {0, 6})
      for (int ni : {0, 1, 59, 277})
        for (int active : {0, 5})
          for (double dc : {0.0, 1e-8}) {
            // Equality rows and strongly active inequalities beyond the variables' count make the
            // system (nearly) singular, which is Ipopt's regularisation's business, not a case here.
            if (active > ni || ne + active > nx) continue;
            const int inactive = ni / 2;
            const Coo m = IpoptKkt(rng, nx, ne, ni, std::min(nx, 5), active, dc, inactive);
            Factored f(m);
            ASSERT_EQ(f.flag, 0) << "nx " << nx << " ne " << ne << " ni " << ni;
            // The dense tail (maxfrt) holds at most the variables and the deferred rows: the
            // inactive rows went as 2x2 pivots, not into it.
            EXPECT_LE(f.maxfrt, std::max(1, nx + ne + active)) << "nx " << nx << " ne " << ne << " ni " << ni;
            const Eigen::MatrixXd d = m.Dense();
            EXPECT_EQ(f.negative, NegativeEigenvalues(d)) << "nx " << nx << " ne " << ne << " ni " << ni;
            // Ipopt's count for a correct step: one negative eigenvalue per constraint row.
            EXPECT_EQ(f.negative, ne + ni);
            const Eigen::VectorXd b = Eigen::VectorXd::NullaryExpr(m.n, [&] { return std::normal_distribution<>()(rng); });
            const Eigen::VectorXd x = f.Solve(b);
            // Backward stable as a dense LU with full pivoting is, within a factor of 100 (the 1x1
            // eliminations of strongly active rows condense a 1e9 barrier term into the variables).
            const Eigen::VectorXd x_lu = d.fullPivLu().solve(b);
            EXPECT_LT(RelativeResidual(d, x, b), std::max(1e-13, 100 * RelativeResidual(d, x_lu, b)))
                << "nx " << nx << " ne " << ne << " ni " << ni << " active " << active << " LU's "
                << RelativeResidual(d, x_lu, b);
            if (active == 0) {
              EXPECT_LT((x - x_lu).norm(), 1e-8 * x.norm());
            }
            ++cases;
            deferred_cases += (ne > 0 || active > 0) ? 1 : 0;
          }
  EXPECT_GT(cases, 50);
  EXPECT_GT(deferred_cases, 20);  // the tail's equality and active rows were exercised
}

TEST(KktLdl, DenseIndefiniteAndZeroDiagonalMatricesUseTheTail) {
  std::mt19937 rng(5);
  std::normal_distribution<double> g;
  for (int n : {1, 2, 7, 60, 120}) {
    // Dense symmetric indefinite: every row is longer than the sparse part takes.
    Coo dense;
    dense.n = n;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j <= i; ++j) dense.Add(i, j, g(rng));
    // [0 B; B' 0] with B square and invertible: no 1x1 pivot exists, n negative eigenvalues.
    Coo saddle;
    saddle.n = 2 * n;
    for (int i = 0; i < n; ++i) {
      saddle.Add(i, i, 0.0);
      saddle.Add(n + i, n + i, 0.0);
      saddle.Add(n + i, i, 3.0 + g(rng) * 0.1);
      if (i + 1 < n) saddle.Add(n + i, i + 1, g(rng));
    }
    for (const Coo* m : {&dense, &saddle}) {
      Factored f(*m);
      ASSERT_EQ(f.flag, 0) << "n " << m->n;
      const Eigen::MatrixXd d = m->Dense();
      EXPECT_EQ(f.negative, NegativeEigenvalues(d)) << "n " << m->n;
      const Eigen::VectorXd b = Eigen::VectorXd::NullaryExpr(m->n, [&] { return g(rng); });
      EXPECT_LT(RelativeResidual(d, f.Solve(b), b), 1e-11) << "n " << m->n;
    }
    EXPECT_EQ(Factored(saddle).negative, n);
  }
}

TEST(KktLdl, SingularIsFlaggedAndBadInputIsRefusedByIndex) {
  Coo singular;  // rank 1
  singular.n = 2;
  singular.Add(0, 0, 1.0);
  singular.Add(1, 0, 1.0);
  singular.Add(1, 1, 1.0);
  EXPECT_EQ(Factored(singular).flag, 3);
  Coo zero;  // a row with nothing in it
  zero.n = 3;
  zero.Add(0, 0, 2.0);
  zero.Add(1, 1, -1.0);
  EXPECT_EQ(Factored(zero).flag, 3);

  Coo out;
  out.n = 2;
  out.Add(0, 0, 1.0);
  out.irn.push_back(3);  // row 3 of a 2 x 2
  out.icn.push_back(1);
  out.a.push_back(1.0);
  EXPECT_EQ(Factored(out).flag, 1);
}

TEST(KktLdl, WorkspaceTooSmallAsksForWhatItNeedsAndThenSucceeds) {
  std::mt19937 rng(3);
  // Equality rows and active inequalities grow the tail beyond the analysis's advice.
  const Coo m = IpoptKkt(rng, 14, 12, 40, 5, 20, 0.0);
  Factored tight(m, 1e-8, 1.0);
  EXPECT_EQ(tight.flag, 0);
  EXPECT_GT(tight.retries, 0);  // the path was taken
  EXPECT_EQ(tight.negative, 52);
  const Eigen::VectorXd b = Eigen::VectorXd::Ones(m.n);
  EXPECT_LT(RelativeResidual(m.Dense(), tight.Solve(b), b), 1e-12);
}

// Rosenbrock in 8 variables with rows that bind: x_i + x_{i+1} <= 1.5 (7 inequalities), sum x = 3
// (an equality), bounds [-2, 2]: the KKT system has every block KktLdl distinguishes.
class BoundRosenbrock : public NlpProblem {
 public:
  int num_variables() const override { return 8; }
  int num_constraints() const override { return 8; }
  void VariableBounds(Eigen::VectorXd* lower, Eigen::VectorXd* upper) const override {
    lower->setConstant(8, -2.0);
    upper->setConstant(8, 2.0);
  }
  void ConstraintBounds(Eigen::VectorXd* lower, Eigen::VectorXd* upper) const override {
    lower->setConstant(8, -1e30);
    upper->setConstant(8, 1.5);
    (*lower)(7) = (*upper)(7) = 3.0;
  }
  bool Evaluate(const Eigen::VectorXd& x, bool with_derivatives, NlpEvaluation* out) override {
    out->f = 0.0;
    out->g.resize(8);
    out->has_derivatives = with_derivatives;
    if (with_derivatives) {
      out->grad_f.setZero(8);
      out->jac_g.setZero(8, 8);
    }
    for (int i = 0; i + 1 < 8; ++i) {
      const double a = x(i + 1) - x(i) * x(i), b = 1.0 - x(i);
      out->f += 100.0 * a * a + b * b;
      out->g(i) = x(i) + x(i + 1);
      if (with_derivatives) {
        out->grad_f(i) += -400.0 * a * x(i) - 2.0 * b;
        out->grad_f(i + 1) += 200.0 * a;
        out->jac_g(i, i) = out->jac_g(i, i + 1) = 1.0;
      }
    }
    out->g(7) = x.sum();
    if (with_derivatives) out->jac_g.row(7).setOnes();
    return true;
  }
};

TEST(KktLdl, IpoptWithItReachesAPointThatMeetsItsKktConditionsAsWithMumps) {
  SolverOptions options;
  options.max_iterations = 3000;
  options.tolerance = 1e-8;
  std::vector<Eigen::VectorXd> solutions;
  for (auto solver : {SolverOptions::LinearSolver::kKktLdl, SolverOptions::LinearSolver::kMumps}) {
    options.linear_solver = solver;
    BoundRosenbrock problem;
    PrimalDual start;
    start.x = Eigen::VectorXd::Constant(8, 0.1);
    const SolveResult r = SolveNlp(problem, start, options);
    ASSERT_TRUE(Converged(r.status)) << ToString(solver) << ": " << r.BriefReport();
    // Stationarity of the Lagrangian, from the problem's own derivatives and the returned multipliers.
    NlpEvaluation e;
    ASSERT_TRUE(problem.Evaluate(r.solution.x, true, &e));
    const Eigen::VectorXd stationarity =
        e.grad_f + e.jac_g.transpose() * r.solution.lambda - r.solution.z_lower + r.solution.z_upper;
    EXPECT_LT(stationarity.cwiseAbs().maxCoeff(), 1e-5) << ToString(solver);
    EXPECT_LT(r.max_violation, 1e-7) << ToString(solver);
    EXPECT_GT(r.solution.lambda.cwiseAbs().maxCoeff(), 1e-3) << "a row binds";
    EXPECT_EQ(LinearSolverFromString(ToString(solver)), solver);
    solutions.push_back(r.solution.x);
  }
  EXPECT_LT((solutions[0] - solutions[1]).cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_FALSE(LinearSolverFromString("ma27").has_value());
}

}  // namespace
}  // namespace spingrasp
