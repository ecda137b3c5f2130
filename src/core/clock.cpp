#include "omnimapper/core/data/clock.h"

#include <spdlog/fmt/fmt.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <thread>

namespace omnimapper::core {

std::int64_t SteadyTimeSource::nowNs() const {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

void SteadyTimeSource::sleepUntilNs(std::int64_t wall_ns) {
  std::this_thread::sleep_until(
      std::chrono::steady_clock::time_point(std::chrono::nanoseconds(wall_ns)));
}

// ---- SystemClock -----------------------------------------------------------

Timestamp SystemClock::now() const {
  return Timestamp(std::chrono::duration_cast<std::chrono::nanoseconds>(
                       std::chrono::system_clock::now().time_since_epoch())
                       .count());
}

WaitResult SystemClock::waitUntil(Timestamp t) {
  const auto deadline = std::chrono::system_clock::time_point(
      std::chrono::duration_cast<std::chrono::system_clock::duration>(
          std::chrono::nanoseconds(t.nanoseconds())));
  std::unique_lock<std::mutex> lock(mutex_);
  // A condition variable rather than sleep_until, so interrupt() wakes us.
  cv_.wait_until(lock, deadline, [this] { return interrupted_; });
  return interrupted_ ? WaitResult::kInterrupted : WaitResult::kReady;
}

void SystemClock::interrupt() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    interrupted_ = true;
  }
  cv_.notify_all();
}

// ---- PlaybackClock ---------------------------------------------------------

Status PlaybackOptions::validate() const {
  if (!(std::isfinite(rate) && rate > 0.0 && rate <= 1e6)) {
    return Status::Error("clock.rate = " + fmt::format("{}", rate) + " is out of range (0, 1e6]");
  }
  if (!(std::isfinite(start_offset_s) && start_offset_s >= 0.0)) {
    return Status::Error("clock.start_offset = " + fmt::format("{}", start_offset_s) +
                         " s must be finite and >= 0");
  }
  if (!(std::isfinite(max_sleep_s) && max_sleep_s > 0.0 && max_sleep_s <= 10.0)) {
    return Status::Error("clock.max_sleep = " + fmt::format("{}", max_sleep_s) +
                         " s is out of range (0, 10]");
  }
  return Status::Ok();
}

Result<std::unique_ptr<PlaybackClock>> PlaybackClock::create(const PlaybackOptions& options,
                                                             std::shared_ptr<TimeSource> source) {
  if (Status s = options.validate(); !s) return s;
  if (!source) source = std::make_shared<SteadyTimeSource>();
  return std::unique_ptr<PlaybackClock>(new PlaybackClock(options, std::move(source)));
}

PlaybackClock::PlaybackClock(const PlaybackOptions& options, std::shared_ptr<TimeSource> source)
    : options_(options), source_(std::move(source)) {}

void PlaybackClock::start(Timestamp first_stamp) {
  std::lock_guard<std::mutex> lock(mutex_);
  startLocked(first_stamp);
}

void PlaybackClock::startLocked(Timestamp first_stamp) {
  started_ = true;
  origin_ = Timestamp(first_stamp.nanoseconds() +
                      static_cast<std::int64_t>(std::llround(options_.start_offset_s * 1e9)));
  wall_start_ = source_->nowNs();
  paused_total_ns_ = 0;
  // A clock paused before start stays paused, counted from the start.
  if (paused_since_) paused_since_ = wall_start_;
}

bool PlaybackClock::started() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return started_;
}

std::int64_t PlaybackClock::activeWallNsLocked() const {
  const std::int64_t now = paused_since_ ? *paused_since_ : source_->nowNs();
  return now - wall_start_ - paused_total_ns_;
}

Timestamp PlaybackClock::nowLocked() const {
  if (!started_) return origin_;
  const double played = static_cast<double>(activeWallNsLocked()) * options_.rate;
  return Timestamp(origin_.nanoseconds() + static_cast<std::int64_t>(std::llround(played)));
}

Timestamp PlaybackClock::now() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return nowLocked();
}

WaitResult PlaybackClock::waitUntil(Timestamp t) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (!started_)
    startLocked(Timestamp(t.nanoseconds() -
                          static_cast<std::int64_t>(std::llround(options_.start_offset_s * 1e9))));
  const std::int64_t max_sleep = static_cast<std::int64_t>(options_.max_sleep_s * 1e9);
  while (true) {
    if (interrupted_) return WaitResult::kInterrupted;
    if (paused_since_) {
      // Paused: nothing is due until resume(); pause() and resume() notify.
      cv_.wait(lock, [this] { return interrupted_ || !paused_since_; });
      continue;
    }
    if (options_.as_fast_as_possible || t <= nowLocked()) return WaitResult::kReady;
    // Wall instant at which t is due: the inverse of nowLocked().
    const double dataset_ahead_ns = static_cast<double>(t.nanoseconds() - origin_.nanoseconds());
    const std::int64_t due = wall_start_ + paused_total_ns_ +
                             static_cast<std::int64_t>(std::ceil(dataset_ahead_ns / options_.rate));
    const std::int64_t wake = std::min(due, source_->nowNs() + max_sleep);
    // Sleep unlocked so pause()/interrupt() can run; slices bound the delay
    // before they take effect.
    lock.unlock();
    source_->sleepUntilNs(wake);
    lock.lock();
  }
}

void PlaybackClock::interrupt() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    interrupted_ = true;
  }
  cv_.notify_all();
}

void PlaybackClock::pause() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!paused_since_) paused_since_ = source_->nowNs();
}

void PlaybackClock::resume() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!paused_since_) return;
    if (started_) paused_total_ns_ += source_->nowNs() - *paused_since_;
    paused_since_.reset();
  }
  cv_.notify_all();
}

bool PlaybackClock::paused() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return paused_since_.has_value();
}

}  // namespace omnimapper::core
