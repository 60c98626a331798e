#pragma once
// Our own factorisation of Ipopt's primal-dual (KKT) matrix, behind Ipopt's MA27 hook.
//
// Debian's Ipopt 3.11 ships MUMPS only; MUMPS takes 92–95 % of each refinement iteration.
// libipopt exports LSL_setMA27 (HSLLoader.h): it sets the function pointers that
// `linear_solver ma27` calls. registerKktFactorization() points them at the four functions below,
// a simplicial (up-looking) LDLᵀ of Davis's LDL with an AMD ordering (Eigen::AMDOrdering),
// implemented with MA27's calling convention exactly as Ipopt's Ma27TSolverInterface calls it:
//
//   MA27ID  defaults of ICNTL(30) / CNTL(5), ours included (kIcntl* below).
//   MA27AD  analysis of the pattern (1-based triplets, either triangle, duplicates allowed):
//           AMD ordering P, elimination tree and column counts of L, kept in IKEEP(3N), the
//           only array that survives to MA27BD (Ipopt reallocates IW and A after MA27AD, sized
//           by INFO(6) and INFO(5)). NSTEPS = 1 tells MA27BD that IW holds nothing yet.
//   MA27BD  numeric factorisation P A Pᵀ = L D Lᵀ from the values A(1:NZ); the factor is kept
//           in IW and A (after the values). INFO(15) = number of negative entries of D (the
//           inertia Ipopt checks). INFO(1): 0 success, 3 singular (a zero pivot, or one below
//           kRelativePivotTolerance × the largest entry of its row: Ipopt then adds δ_c),
//           -3 / -4 IW / A too short (INFO(2) the length needed), kInfoBreakdown for a
//           non-finite value or pivot (Ipopt stops with Error_In_Step_Computation;
//           lastKktBreakdown() says what and where).
//   MA27CD  solve in place of RHS with the last factor (W, MAXFRT = N, is the work vector).
//
// Everything a solve needs lives in the arrays Ipopt owns (IKEEP, IW, A, NSTEPS, MAXFRT): no
// heap object outlives a call, several solves may run in several threads at once. Only the
// statistics and the last breakdown are thread_local plain values.
//
// Two choices beyond a plain LDLᵀ, both on by default (ICNTL flags, tested either way):
//   Static regularisation (ICNTL(kIcntlStaticRegularisation)): a pivot whose diagonal entry of
//     the matrix is ≤ 0 gets −kStaticRegularisation added. Without pivoting, AMD puts some
//     constraint rows (zero diagonal, −δ_c) ahead of their variables; their exact zero pivots
//     would cost Ipopt a δ_c retrial each. Ipopt's iterative refinement with the true matrix
//     removes the 1e-8 perturbation from the step.
//   Skip of the doomed δ_w = 0 trial (ICNTL(kIcntlSkipDoomedTrial)): Ipopt tries δ_w = 0 first
//     at every iteration, which on this non-convex problem nearly always has the wrong inertia.
//     After kRejectionsBeforeSkip such first trials in a row were rejected (a factorisation
//     that succeeded was followed by the same matrix with another diagonal), the first trial
//     of a new matrix is answered "wrong inertia" (INFO(15) = N) without factorising; every
//     kProbeInterval-th new matrix is still factorised, to notice when δ_w = 0 works again.
//     A new matrix is one whose off-diagonal values differ (a hash kept in IW). If the caller
//     does not check the inertia and solves with a skipped factor (Ipopt does not do this for
//     the KKT systems; its least-squares multipliers come before any rejection), MA27CD
//     returns NaN, never a stale solution.
#include <string>

namespace omniplan::kkt {

// 0-based positions in ICNTL(30) of our flags (MA27 itself uses ICNTL(1:5)).
constexpr int kIcntlStaticRegularisation = 20;  // 1: on (default), 0: off
constexpr int kIcntlSkipDoomedTrial = 21;       // 1: on (default), 0: off

constexpr double kStaticRegularisation = 1e-8;     // −this on pivots with a_kk ≤ 0
constexpr double kRelativePivotTolerance = 1e-14;  // |d_k| below this × max_j |a_kj|: singular
constexpr int kRejectionsBeforeSkip = 2;
constexpr int kProbeInterval = 8;        // of the new matrices while skipping, factorise every 8th
constexpr int kInfoBreakdown = -101;     // INFO(1) of a breakdown (non-finite value or pivot)
constexpr int kNstepsFreshAnalysis = 1;  // NSTEPS from MA27AD: IW holds no state yet
constexpr int kNstepsStateValid = 2;     // NSTEPS after MA27BD: IW holds our header

// What MA27ID writes into our ICNTL flags: set per thread before Ipopt's solve (Ipopt calls
// MA27ID while it initialises, in the thread that solves).
struct KktOptions {
  bool static_regularisation = true;
  bool skip_doomed_trial = true;
};
void setKktOptionsForThisThread(const KktOptions& options);

// MA27's four routines with Fortran (pointer) arguments, as in HSLLoader.h's ma27*_t.
void ma27id(int* icntl, double* cntl);
void ma27ad(int* n, int* nz, const int* irn, const int* icn, int* iw, int* liw, int* ikeep,
            int* iw1, int* nsteps, int* iflag, int* icntl, double* cntl, int* info, double* ops);
void ma27bd(int* n, int* nz, const int* irn, const int* icn, double* a, int* la, int* iw, int* liw,
            int* ikeep, int* nsteps, int* maxfrt, int* iw1, int* icntl, double* cntl, int* info);
void ma27cd(int* n, double* a, int* la, int* iw, int* liw, double* w, int* maxfrt, double* rhs,
            int* iw1, int* nsteps, int* icntl, double* cntl);

// Points Ipopt's MA27 at the functions above (once per process; thread-safe).
void registerKktFactorization();

// Ipopt then needs: linear_solver ma27, linear_system_scaling none (MC19 is absent from Debian's
// Ipopt), ma27_pivtolmax = ma27_pivtol (we do not pivot: a higher tolerance is no help, and
// Ipopt's "increase quality" would only refactorise the same matrix), ma27_ignore_singularity
// no (the default: after INFO(1) = 3 there is no factor to solve with). solveCollocation sets
// them.

// Counts of this thread's MA27BD calls since the last reset.
struct KktStatistics {
  long analyses = 0;        // MA27AD
  long factorizations = 0;  // numeric factorisations done
  long skipped = 0;         // δ_w = 0 trials answered without factorising
  long singular = 0;        // factorisations that reported INFO(1) = 3
  long breakdowns = 0;      // INFO(1) = kInfoBreakdown
};
KktStatistics kktStatistics();
void resetKktStatistics();

// What the last breakdown in this thread was ("" if none since resetKktStatistics()).
std::string lastKktBreakdown();

}  // namespace omniplan::kkt
