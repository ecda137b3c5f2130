// Clocks: playback pacing against a fake time source (no real sleeps), rate,
// as-fast-as-possible, start offset, pause/resume, interrupt.
#include "omnimapper/core/data/clock.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

namespace omnimapper::core {
namespace {

/// Time moves only when someone sleeps (or the test advances it).
class FakeTimeSource : public TimeSource {
 public:
  std::int64_t nowNs() const override { return now_.load(); }
  void sleepUntilNs(std::int64_t wall_ns) override {
    sleeps_.fetch_add(1);
    std::int64_t cur = now_.load();
    while (wall_ns > cur && !now_.compare_exchange_weak(cur, wall_ns)) {
    }
  }
  void advance(std::int64_t ns) { now_.fetch_add(ns); }
  int sleeps() const { return sleeps_.load(); }

 private:
  std::atomic<std::int64_t> now_{5'000'000'000};  // arbitrary origin
  std::atomic<int> sleeps_{0};
};

constexpr std::int64_t kSec = 1'000'000'000;
Timestamp sec(double s) { return Timestamp::fromSeconds(s); }

std::unique_ptr<PlaybackClock> makeClock(const PlaybackOptions& o,
                                         std::shared_ptr<TimeSource> src) {
  auto c = PlaybackClock::create(o, std::move(src));
  EXPECT_TRUE(c.ok()) << c.error();
  return std::move(c).value();
}

TEST(PlaybackClockTest, RealTimePacingFollowsTheStamps) {
  auto src = std::make_shared<FakeTimeSource>();
  auto clock = makeClock(PlaybackOptions{}, src);
  const std::int64_t wall0 = src->nowNs();
  const Timestamp first = sec(1000.0);
  clock->start(first);
  // Irregular stamps (ns offsets): each wait ends exactly when its stamp is due.
  for (std::int64_t dt : std::initializer_list<std::int64_t>{0, 100'000'000, 350'000'001, 2 * kSec,
                                                             2 * kSec, 7'250'000'000}) {
    ASSERT_EQ(clock->waitUntil(Timestamp(first.nanoseconds() + dt)), WaitResult::kReady);
    EXPECT_EQ(src->nowNs() - wall0, dt) << dt;
  }
  EXPECT_EQ(clock->now(), sec(1007.25));
  // A stamp already in the past: no waiting.
  const int sleeps = src->sleeps();
  EXPECT_EQ(clock->waitUntil(sec(1003.0)), WaitResult::kReady);
  EXPECT_EQ(src->sleeps(), sleeps);
}

TEST(PlaybackClockTest, RateScalesWallTimeAndSleepsAreSliced) {
  auto src = std::make_shared<FakeTimeSource>();
  PlaybackOptions o;
  o.rate = 4.0;
  o.max_sleep_s = 0.05;
  auto clock = makeClock(o, src);
  const std::int64_t wall0 = src->nowNs();
  clock->start(sec(0));
  ASSERT_EQ(clock->waitUntil(sec(10.0)), WaitResult::kReady);
  EXPECT_EQ(src->nowNs() - wall0, 10 * kSec / 4);  // 2.5 s of wall time
  EXPECT_GE(src->sleeps(), 50);                    // 2.5 s in slices of at most 50 ms
  EXPECT_EQ(clock->now(), sec(10.0));
}

TEST(PlaybackClockTest, AsFastAsPossibleNeverWaits) {
  auto src = std::make_shared<FakeTimeSource>();
  PlaybackOptions o;
  o.as_fast_as_possible = true;
  auto clock = makeClock(o, src);
  clock->start(sec(0));
  for (int i = 0; i < 100; ++i) ASSERT_EQ(clock->waitUntil(sec(i * 10.0)), WaitResult::kReady);
  EXPECT_EQ(src->sleeps(), 0);
}

TEST(PlaybackClockTest, StartOffsetSkipsAheadThenPaces) {
  auto src = std::make_shared<FakeTimeSource>();
  PlaybackOptions o;
  o.start_offset_s = 10.0;
  auto clock = makeClock(o, src);
  const std::int64_t wall0 = src->nowNs();
  clock->start(sec(100.0));
  EXPECT_EQ(clock->now(), sec(110.0));
  ASSERT_EQ(clock->waitUntil(sec(105.0)), WaitResult::kReady);  // before the offset: immediate
  EXPECT_EQ(src->nowNs(), wall0);
  ASSERT_EQ(clock->waitUntil(sec(112.0)), WaitResult::kReady);
  EXPECT_EQ(src->nowNs() - wall0, 2 * kSec);
}

TEST(PlaybackClockTest, WaitUntilBeforeStartAnchorsAtTheFirstStamp) {
  auto src = std::make_shared<FakeTimeSource>();
  auto clock = makeClock(PlaybackOptions{}, src);
  const std::int64_t wall0 = src->nowNs();
  EXPECT_FALSE(clock->started());
  ASSERT_EQ(clock->waitUntil(sec(50.0)), WaitResult::kReady);
  EXPECT_TRUE(clock->started());
  EXPECT_EQ(src->nowNs(), wall0);
  ASSERT_EQ(clock->waitUntil(sec(51.5)), WaitResult::kReady);
  EXPECT_EQ(src->nowNs() - wall0, kSec + kSec / 2);
}

TEST(PlaybackClockTest, PausedTimeDoesNotCount) {
  auto src = std::make_shared<FakeTimeSource>();
  auto clock = makeClock(PlaybackOptions{}, src);
  const std::int64_t wall0 = src->nowNs();
  clock->start(sec(0));
  src->advance(1 * kSec);
  clock->pause();
  EXPECT_TRUE(clock->paused());
  src->advance(5 * kSec);             // five wall seconds paused
  EXPECT_EQ(clock->now(), sec(1.0));  // time stood still
  clock->resume();
  EXPECT_FALSE(clock->paused());
  ASSERT_EQ(clock->waitUntil(sec(3.0)), WaitResult::kReady);
  EXPECT_EQ(src->nowNs() - wall0, 8 * kSec);  // 3 s played + 5 s paused
}

TEST(PlaybackClockTest, WaitBlocksWhilePausedUntilResumed) {
  auto src = std::make_shared<FakeTimeSource>();
  auto clock = makeClock(PlaybackOptions{}, src);
  clock->start(sec(0));
  clock->pause();
  std::atomic<bool> returned{false};
  std::thread t([&] {
    EXPECT_EQ(clock->waitUntil(sec(0.0)), WaitResult::kReady);  // due, but paused
    returned.store(true);
  });
  // No sleep needed for correctness: the waiter cannot return before resume()
  // because it blocks on the condition variable while paused.
  EXPECT_FALSE(returned.load());
  clock->resume();
  t.join();
  EXPECT_TRUE(returned.load());
}

TEST(PlaybackClockTest, InterruptWakesAPausedWaiter) {
  auto src = std::make_shared<FakeTimeSource>();
  auto clock = makeClock(PlaybackOptions{}, src);
  clock->start(sec(0));
  clock->pause();
  std::thread t([&] { EXPECT_EQ(clock->waitUntil(sec(100.0)), WaitResult::kInterrupted); });
  clock->interrupt();
  t.join();
  EXPECT_EQ(clock->waitUntil(sec(0.0)), WaitResult::kInterrupted);  // and every later wait
}

TEST(PlaybackClockTest, OptionsAreValidated) {
  PlaybackOptions o;
  o.rate = 0.0;
  auto c = PlaybackClock::create(o);
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.error().find("clock.rate"), std::string::npos);
  o.rate = 1.0;
  o.start_offset_s = -1.0;
  EXPECT_FALSE(PlaybackClock::create(o).ok());
}

TEST(SystemClockTest, PastDeadlineReturnsAndInterruptWakes) {
  SystemClock clock;
  const Timestamp now = clock.now();
  EXPECT_GT(now.nanoseconds(), 1'500'000'000LL * kSec);  // after 2017: a Unix epoch time
  EXPECT_EQ(clock.waitUntil(Timestamp(now.nanoseconds() - kSec)), WaitResult::kReady);
  std::thread t([&] {
    EXPECT_EQ(clock.waitUntil(Timestamp(now.nanoseconds() + 3600 * kSec)),
              WaitResult::kInterrupted);
  });
  clock.interrupt();
  t.join();
}

}  // namespace
}  // namespace omnimapper::core
