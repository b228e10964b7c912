// The NLP helpers of nlp/: SlotTable against a std::map reference (and its dense and hashed
// lookups against each other), EvaluationCache's keying on x and its stages, allocation-free.
#include <map>
#include <random>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "flatquad/nlp/evaluation_cache.hpp"
#include "flatquad/nlp/slot_table.hpp"

namespace {

using flatquad::nlp::EvaluationCache;
using flatquad::nlp::SlotTable;

// Slots in the order of first use, one per distinct entry, whatever the lookup.
TEST(SlotTable, NumbersDistinctEntriesInFirstUseOrder) {
  std::mt19937 rng(4);
  std::uniform_int_distribution<int> row(0, 299), col(0, 499);
  SlotTable dense(300, 500);      // 1.5e5 possible entries: a dense index
  SlotTable hashed(300, 500000);  // 1.5e8: a hash map
  std::map<std::pair<int, int>, int> reference;
  for (int k = 0; k < 20000; ++k) {
    const int r = row(rng), c = col(rng);
    const auto [it, inserted] = reference.try_emplace({r, c}, static_cast<int>(reference.size()));
    EXPECT_EQ(dense.slot(r, c), it->second);
    EXPECT_EQ(hashed.slot(r, c), it->second);
  }
  EXPECT_EQ(dense.size(), static_cast<int>(reference.size()));
  const flatquad::nlp::Sparsity a = dense.release(), b = hashed.release();
  EXPECT_EQ(a.rows, b.rows);
  EXPECT_EQ(a.cols, b.cols);
  for (const auto& [entry, slot] : reference) {
    EXPECT_EQ(a.rows[static_cast<std::size_t>(slot)], entry.first);
    EXPECT_EQ(a.cols[static_cast<std::size_t>(slot)], entry.second);
  }
}

TEST(SlotTable, SymmetricTablesKeepTheLowerTriangle) {
  SlotTable h(10, 10, true);
  EXPECT_EQ(h.slot(2, 7), 0);
  EXPECT_EQ(h.slot(7, 2), 0);  // the same entry
  EXPECT_EQ(h.slot(3, 3), 1);
  EXPECT_EQ(h.pattern().rows, (std::vector<int>{7, 3}));
  EXPECT_EQ(h.pattern().cols, (std::vector<int>{2, 3}));
}

TEST(EvaluationCache, KeysOnXAndTrustsNewXOnlyForTheSamePoint) {
  EvaluationCache cache(2);
  const double x[2] = {1.0, 2.0}, y[2] = {1.0, 2.5};
  EXPECT_FALSE(cache.at(x, false));  // empty: never served
  EXPECT_TRUE(cache.at(x, false));
  EXPECT_FALSE(cache.at(x, true));   // new_x: recompute
  EXPECT_FALSE(cache.at(y, false));  // another point despite new_x == false
  EXPECT_TRUE(cache.at(y, false));
}

TEST(EvaluationCache, StagesRunOncePerPointAndDerivativesRiseInOrder) {
  EvaluationCache cache(1);
  int values = 0, first = 0, second = 0;
  auto value_pass = [&] {
    ++values;
    return true;
  };
  auto derivative_pass = [&](int order) {
    ++(order == 2 ? second : first);
    return order == 1;
  };
  const double x[1] = {0.5}, y[1] = {0.75};
  const long before = flatquad::testing::heap_allocations();
  cache.at(x, true);
  EXPECT_TRUE(cache.values(value_pass));
  EXPECT_TRUE(cache.values(value_pass));
  EXPECT_EQ(values, 1);
  EXPECT_TRUE(cache.derivatives(1, derivative_pass));
  EXPECT_TRUE(cache.derivatives(1, derivative_pass));
  EXPECT_FALSE(cache.derivatives(2, derivative_pass));  // second order asked: computed (fails)
  EXPECT_FALSE(cache.derivatives(1, derivative_pass));  // covered by order 2: its result
  EXPECT_EQ(first, 1);
  EXPECT_EQ(second, 1);
  cache.at(y, false);  // a new point: every stage again
  EXPECT_TRUE(cache.values(value_pass));
  EXPECT_TRUE(cache.derivatives(1, derivative_pass));
  EXPECT_EQ(values, 2);
  EXPECT_EQ(first, 2);
  EXPECT_EQ(flatquad::testing::heap_allocations() - before, 0);
}

}  // namespace
