// KktLdl: a symmetric indefinite LDL^T factorisation for Ipopt's KKT systems, behind MA27's calling
// convention so that Ipopt 3.11's MA27 interface drives it (HSLLoader's LSL_setMA27; SolveNlp with
// SolverOptions::LinearSolver::kKktLdl).
//
// Why: our NLPs have 14-40 variables and 60-600 rows. Ipopt's augmented system is then mostly slack
// and multiplier rows that touch a handful of variables, and MUMPS 5.5 spends more time on its own
// bookkeeping per call (save-file names, workspace, Fortran string compares) than on the arithmetic.
// Here the low-degree rows are eliminated one by one with 1x1 pivots (a threshold test defers a
// pivot that is too small: equality multipliers, strongly active inequalities) and what remains, the
// variables with the deferred rows, is factorised densely by LAPACK's Bunch-Kaufman (dsytrf), whose
// 1x1 and 2x2 pivots give the inertia Ipopt checks.
//
// The factors live in the caller's arrays A and IW (as MA27's do), so the functions keep no state
// between calls and are safe to run in several threads at once.
//
// Conventions are MA27's (1-based IRN/ICN of one triangle, duplicates summed) and so are the INFO
// fields Ipopt reads: INFO(1) flag (0 ok, 1 index out of range in the analysis, 3 singular, -3 / -4
// IW / A too small with the size needed in INFO(2)), INFO(5) / INFO(6) the A / IW sizes advised, INFO(15)
// the number of negative eigenvalues. CNTL(1) is the pivot threshold u (a 1x1 pivot d of the sparse
// part is taken when |d| > CNTL(3) and |d| >= u max |column|), CNTL(3) the magnitude below which a
// pivot counts as zero.
#pragma once

namespace spingrasp::kkt_ldl {

/// MA27ID: defaults (u = 0.1, no zero tolerance).
void Initialise(int* icntl, double* cntl);
/// MA27AD: checks the pattern, orders the candidates (IKEEP) and advises the sizes of A and IW.
void Analyse(int* n, int* nz, const int* irn, const int* icn, int* iw, int* liw, int* ikeep, int* iw1, int* nsteps,
             int* iflag, int* icntl, double* cntl, int* info, double* ops);
/// MA27BD: factorises the values a[0, nz) (then overwritten by the factors).
void Factorise(int* n, int* nz, const int* irn, const int* icn, double* a, int* la, int* iw, int* liw, int* ikeep,
               int* nsteps, int* maxfrt, int* iw1, int* icntl, double* cntl, int* info);
/// MA27CD: solves A x = rhs in place with the factors; w has maxfrt entries.
void Solve(int* n, double* a, int* la, int* iw, int* liw, double* w, int* maxfrt, double* rhs, int* iw1, int* nsteps,
           int* icntl, double* cntl);

/// Registers these four with Ipopt as its MA27 (once per process; further calls do nothing).
void RegisterWithIpopt();

}  // namespace spingrasp::kkt_ldl
