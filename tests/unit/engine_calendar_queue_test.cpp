// The calendar queue must pop exactly in (key, id) order whatever its bucket width, through
// updates, erasures, late insertions, empty years and infinite keys. Checked against std::set.
#include <gtest/gtest.h>

#include <set>
#include <utility>

#include "core/rng.hpp"
#include "engine/calendar_queue.hpp"

namespace granshear {
namespace {

void random_workout(double width, int buckets, std::uint64_t seed) {
  const int n = 500;
  Rng rng(seed);
  CalendarQueue q;
  q.reset(n, 0.0, width, buckets);
  std::set<std::pair<double, int>> ref;
  std::vector<double> key(n, -1);
  auto set = [&](int id, double t) {
    if (key[id] >= 0 || key[id] == INFINITY) ref.erase({key[id], id});
    key[id] = t;
    ref.insert({t, id});
    q.set(id, t);
  };
  double now = 0;
  for (int id = 0; id < n; ++id) set(id, now + rng.uniform() * 10);
  for (int step = 0; step < 20000; ++step) {
    ASSERT_EQ(static_cast<std::size_t>(q.size()), ref.size());
    const int top = q.top();
    if (ref.begin()->first == INFINITY) {
      ASSERT_EQ(top, CalendarQueue::kNone);  // only never-events left
      break;
    }
    ASSERT_EQ(top, ref.begin()->second);
    ASSERT_EQ(q.key(top), ref.begin()->first);
    now = q.key(top);
    q.pop();
    ref.erase(ref.begin());
    key[top] = -1;
    // Reschedule the popped id, sometimes now (a tie), sometimes far ahead, sometimes never.
    const double u = rng.uniform();
    const double t = u < 0.05 ? now
                              : (u < 0.1 ? now + 1e3 * rng.uniform()
                                         : (u < 0.11 ? INFINITY : now + rng.uniform()));
    set(top, t);
    // Move some other id (an invalidated prediction), occasionally into the current bucket.
    const int other = static_cast<int>(rng.uniform() * n);
    if (key[other] >= 0 && key[other] != INFINITY) set(other, now + rng.uniform() * 2);
    if (rng.uniform() < 0.02) {
      const int e = static_cast<int>(rng.uniform() * n);
      if (q.contains(e)) {
        q.erase(e);
        ref.erase({key[e], e});
        key[e] = -1;
      }
    }
  }
}

TEST(CalendarQueue, PopsInKeyOrderForAnyBucketWidth) {
  random_workout(0.01, 64, 1);    // many buckets per unit time, short year: lots of overflow
  random_workout(0.5, 16, 2);     // few wide buckets
  random_workout(1e-5, 1000, 3);  // events spread over many empty years
  random_workout(100.0, 4, 4);    // everything in one bucket: one large sorted array
}

TEST(CalendarQueue, TiesBreakBySmallerId) {
  CalendarQueue q;
  q.reset(4, 0.0, 0.1, 8);
  q.set(3, 1.0);
  q.set(1, 1.0);
  q.set(2, 1.0);
  q.set(0, 2.0);
  EXPECT_EQ(q.top(), 1);
  q.pop();
  EXPECT_EQ(q.top(), 2);
  q.pop();
  EXPECT_EQ(q.top(), 3);
  q.pop();
  EXPECT_EQ(q.top(), 0);
}

TEST(CalendarQueue, OnlyInfiniteKeysMeansEmpty) {
  CalendarQueue q;
  q.reset(2, 0.0, 1.0, 4);
  q.set(0, INFINITY);
  q.set(1, INFINITY);
  EXPECT_EQ(q.top(), CalendarQueue::kNone);
  EXPECT_EQ(q.top_key(), INFINITY);
}

}  // namespace
}  // namespace granshear
