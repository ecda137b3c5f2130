// Clocks that pace the run loop.
//
//   TimeSource     a monotonic wall clock that can sleep; injectable, so tests
//                  drive pacing with a fake source and never sleep for real.
//   Clock          now() and waitUntil(t) in some time base.
//   SystemClock    live operation: now() is the system time (Unix epoch ns),
//                  waitUntil(t) sleeps until the system time reaches t.
//   PlaybackClock  replays a recorded dataset: dataset time advances with
//                  wall time times a rate factor (or as fast as possible),
//                  with pause/resume and a start offset.
//
// The run loop paces each element with `clock.waitUntil(element.stamp)`
// before dispatching it.
//
// Thread-safety: PlaybackClock and SystemClock are thread-safe; pause(),
// resume() and interrupt() are meant to be called from another thread (UI,
// signal watcher) while the run loop blocks in waitUntil().
#pragma once

#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>

#include "omnimapper/core/base/status.h"
#include "omnimapper/core/base/timestamp.h"

namespace omnimapper::core {

/// A monotonic wall clock in nanoseconds (arbitrary origin).
class TimeSource {
 public:
  virtual ~TimeSource() = default;
  virtual std::int64_t nowNs() const = 0;
  /// Blocks until nowNs() >= wall_ns (returns at once if already past). May
  /// return early (spurious wake-up); callers re-check.
  virtual void sleepUntilNs(std::int64_t wall_ns) = 0;
};

/// std::chrono::steady_clock and std::this_thread::sleep_until.
class SteadyTimeSource : public TimeSource {
 public:
  std::int64_t nowNs() const override;
  void sleepUntilNs(std::int64_t wall_ns) override;
};

/// How waitUntil() returned.
enum class WaitResult {
  kReady,       ///< the requested time has been reached
  kInterrupted  ///< interrupt() was called; the caller should stop
};

class Clock {
 public:
  virtual ~Clock() = default;
  /// The current time in this clock's time base.
  virtual Timestamp now() const = 0;
  /// Blocks until now() >= t, or until interrupted.
  virtual WaitResult waitUntil(Timestamp t) = 0;
  /// Makes the current and every later waitUntil() return kInterrupted.
  virtual void interrupt() = 0;
};

/// Wall-clock time for live sensors: Unix epoch nanoseconds.
class SystemClock : public Clock {
 public:
  Timestamp now() const override;
  WaitResult waitUntil(Timestamp t) override;
  void interrupt() override;

 private:
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  bool interrupted_ = false;
};

struct PlaybackOptions {
  /// Dataset seconds per wall second: 1 real time, 2 twice as fast. Range (0, 1e6].
  double rate = 1.0;
  /// Deliver every element immediately (no pacing); rate is ignored.
  bool as_fast_as_possible = false;
  /// Dataset seconds after the first element at which paced playback begins;
  /// earlier elements are delivered without waiting. Range [0, inf).
  double start_offset_s = 0.0;
  /// Longest single sleep, so pause() and interrupt() take effect promptly
  /// while waiting for a distant element. Range (0, 10] seconds.
  double max_sleep_s = 0.05;

  Status validate() const;
};

/// Maps dataset time to wall time: the dataset instant `origin + offset` is
/// played at the wall instant of start(); afterwards
///   dataset_time = origin + offset + rate * (wall - wall_start - paused).
class PlaybackClock : public Clock {
 public:
  /// Null `source` means SteadyTimeSource. Fails when options do not validate.
  static Result<std::unique_ptr<PlaybackClock>> create(
      const PlaybackOptions& options, std::shared_ptr<TimeSource> source = nullptr);

  /// Anchors playback: `first_stamp` is the dataset's first element time.
  /// Called by the run loop once; waitUntil() before start() starts the clock
  /// at the first stamp it is asked for.
  void start(Timestamp first_stamp);
  bool started() const;

  /// The dataset time being played now (the start stamp plus offset before
  /// start(): time stands still while paused).
  Timestamp now() const override;
  /// Blocks until the dataset time `t` is due (not at all in
  /// as-fast-as-possible mode or for t before the start offset); waits while
  /// paused.
  WaitResult waitUntil(Timestamp t) override;
  void interrupt() override;

  void pause();
  void resume();
  bool paused() const;
  const PlaybackOptions& options() const { return options_; }

 private:
  PlaybackClock(const PlaybackOptions& options, std::shared_ptr<TimeSource> source);
  void startLocked(Timestamp first_stamp);
  // Wall time minus the wall time spent paused, since start.
  std::int64_t activeWallNsLocked() const;
  Timestamp nowLocked() const;

  PlaybackOptions options_;
  std::shared_ptr<TimeSource> source_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  bool started_ = false;
  Timestamp origin_;  // dataset time played at wall_start_ (first + offset)
  std::int64_t wall_start_ = 0;
  std::int64_t paused_total_ns_ = 0;
  std::optional<std::int64_t> paused_since_;
  bool interrupted_ = false;
};

}  // namespace omnimapper::core
