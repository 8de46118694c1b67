// The camera planners' shared kernels (src/observer/internal.h): the nine moves, and the
// relax kernel of the optimal planner and the executor's viability pass, against a plain
// scalar statement of the same step, bit for bit.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "../../src/observer/internal.h"

namespace tourgen {
namespace {

TEST(ObserverKernels, MoveOfInvertsTheMoveTable) {
  for (int m = 0; m < kMoves; ++m) EXPECT_EQ(moveOf(kDi[m], kDj[m]), m);
  EXPECT_EQ(kDi[0], 0);
  EXPECT_EQ(kDj[0], 0);
  EXPECT_EQ(moveOf(2, 0), -1);
  EXPECT_EQ(moveOf(0, -2), -1);
}

/// The relax step written plainly: what relaxMoveRow must do, one cell at a time.
void relaxReference(const std::vector<double>& other_cost, const std::vector<double>& from_u,
                    const std::vector<double>& from_v, const std::vector<double>& to_u, const std::vector<double>& to_v,
                    std::vector<double>& best, std::vector<double>& best_move, int ja, int jb, bool world, double w4,
                    double limit_m, int m) {
  for (int j = ja; j <= jb; ++j) {
    const double du = to_u[j] - from_u[j], dv = to_v[j] - from_v[j];
    const double cost = other_cost[j] + (world ? w4 * std::sqrt(du * du + dv * dv) : w4);
    if (moveWithinLimit(du, dv, limit_m) && cost < best[j]) best[j] = cost, best_move[j] = m;
  }
}

TEST(ObserverKernels, RelaxMoveRowMatchesThePlainStepBitForBit) {
  const double inf = std::numeric_limits<double>::infinity();
  std::mt19937 rng(32);
  std::uniform_real_distribution<double> pos(-1.0, 1.0), cost(0.0, 3.0);
  const int n = 203;  // not a multiple of the vector width: the loop's tail runs too
  const double limit_m = 1.0;
  for (int world = 0; world < 2; ++world) {
    std::vector<double> best(n, inf), best_move(n, -1), ref_best(n, inf), ref_move(n, -1);
    for (int m = 0; m < kMoves; ++m) {
      std::vector<double> other(n), fu(n), fv(n), tu(n), tv(n);
      for (int j = 0; j < n; ++j) {
        other[j] = j % 17 == 0 ? inf : cost(rng);
        fu[j] = pos(rng), fv[j] = pos(rng), tu[j] = pos(rng), tv[j] = pos(rng);
      }
      tu[5] = fu[5] + 1.0, tv[5] = fv[5];  // exactly at the limit: within
      const int ja = m, jb = n - 1 - m;
      const double w4 = 0.25 + 0.1 * m;
      if (world)
        relaxMoveRow(other.data(), fu.data(), fv.data(), tu.data(), tv.data(), best.data(), best_move.data(), ja, jb,
                     WorldF4{w4}, limit_m, m);
      else
        relaxMoveRow(other.data(), fu.data(), fv.data(), tu.data(), tv.data(), best.data(), best_move.data(), ja, jb,
                     PaperF4{w4}, limit_m, m);
      relaxReference(other, fu, fv, tu, tv, ref_best, ref_move, ja, jb, world != 0, w4, limit_m, m);
    }
    for (int j = 0; j < n; ++j) {
      EXPECT_EQ(best_move[j], ref_move[j]) << "world " << world << " j " << j;
      if (std::isinf(ref_best[j])) EXPECT_TRUE(std::isinf(best[j]));
      else EXPECT_EQ(best[j], ref_best[j]) << "world " << world << " j " << j;  // bit for bit
    }
  }
}

TEST(ObserverKernels, RelaxMoveRowKeepsTheFirstOfEqualMoves) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> other(8, 1.0), u(8, 0.0), v(8, 0.0), best(8, inf), best_move(8, -1);
  for (int m = 1; m <= 2; ++m)
    relaxMoveRow(other.data(), u.data(), v.data(), u.data(), v.data(), best.data(), best_move.data(), 0, 7, PaperF4{0.5},
                 1.0, m);
  for (int j = 0; j < 8; ++j) EXPECT_EQ(best_move[j], 1.0);
  EXPECT_EQ(best[3], 1.5);
}

}  // namespace
}  // namespace tourgen
