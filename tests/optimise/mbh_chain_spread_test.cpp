// How far apart the chains' bests lie (mbh.hpp chain_spread), the measure behind the run's
// "chains disagree" warning.
#include <gtest/gtest.h>

#include "optimise/mbh.hpp"

namespace trajopt::optimise {
namespace {

MbhResult with_chains(const std::vector<std::pair<double, bool>>& bests) {
  MbhResult r;
  for (unsigned c = 0; c < bests.size(); ++c) {
    MbhChainSummary s;
    s.chain = c;
    s.best.objective = bests[c].first;
    s.best.feasible = bests[c].second;
    s.best.failed = false;
    s.best.violation = bests[c].second ? 0.0 : 1.0;
    r.chains.push_back(s);
  }
  return r;
}

TEST(ChainSpread, BestAndWorstOfTheFeasibleChains) {
  // 1.4115 vs 1.4220 (GLOM 141.15 vs 142.20 kg): (1.4220 − 1.4115) / 1.4115 = 0.744 %.
  const ChainSpread s = chain_spread(with_chains({{1.4220, true}, {1.4115, true}, {1.4150, true}}));
  EXPECT_EQ(s.chains, 3u);
  EXPECT_EQ(s.feasible_chains, 3u);
  EXPECT_EQ(s.best_chain, 1u);
  EXPECT_EQ(s.worst_chain, 0u);
  EXPECT_DOUBLE_EQ(s.best_objective, 1.4115);
  EXPECT_DOUBLE_EQ(s.worst_objective, 1.4220);
  EXPECT_NEAR(s.relative, 0.0105 / 1.4115, 1e-15);
  EXPECT_TRUE(s.disagree(chain_spread_threshold));
  EXPECT_FALSE(s.disagree(0.01));
}

TEST(ChainSpread, ChainsThatAgreeDoNotDisagree) {
  const ChainSpread s = chain_spread(with_chains({{1.411511, true}, {1.411515, true}}));
  EXPECT_NEAR(s.relative, 4e-6 / 1.411511, 1e-12);
  EXPECT_FALSE(s.disagree(chain_spread_threshold));
  EXPECT_FALSE(chain_spread(with_chains({{2.0, true}})).disagree(chain_spread_threshold));  // one chain
}

TEST(ChainSpread, AChainWithoutAFeasiblePointDisagrees) {
  const ChainSpread s = chain_spread(with_chains({{0.5, false}, {1.4115, true}}));
  EXPECT_EQ(s.feasible_chains, 1u);
  EXPECT_EQ(s.best_chain, 1u);
  EXPECT_EQ(s.worst_chain, 1u);
  EXPECT_EQ(s.relative, 0.0);
  EXPECT_TRUE(s.disagree(chain_spread_threshold));
  // No chain feasible: nothing to compare (the run reports infeasible anyway).
  EXPECT_FALSE(chain_spread(with_chains({{0.5, false}, {0.7, false}})).disagree(chain_spread_threshold));
}

}  // namespace
}  // namespace trajopt::optimise
