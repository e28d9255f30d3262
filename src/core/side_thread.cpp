#include "core/side_thread.hpp"

#include <chrono>

namespace afada {

namespace {
// Spin with the pause instruction for a few microseconds, then yield the core to
// any other thread that wants it (a second test process, say) for up to a
// millisecond, longer than a typical step of either job; then sleep.
constexpr int kPauseRounds = 256;
constexpr auto kSpin = std::chrono::microseconds(1000);

void pause() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}
}  // namespace

SideThread::SideThread() : thread_([this] { loop(); }) {}

// Sequentially consistent: notify_one reads libstdc++'s waiter count, which must
// not be read before the new state is visible (else a waiter could sleep on).
void SideThread::set(int state) {
  state_.store(state, std::memory_order_seq_cst);
  state_.notify_one();
}

SideThread::~SideThread() {
  set(kQuit);
  thread_.join();
}

int SideThread::await_change(int from) const {
  for (int i = 0; i < kPauseRounds; ++i) {
    if (const int s = state_.load(std::memory_order_acquire); s != from) return s;
    pause();
  }
  const auto give_up = std::chrono::steady_clock::now() + kSpin;
  while (std::chrono::steady_clock::now() < give_up) {
    if (const int s = state_.load(std::memory_order_acquire); s != from) return s;
    std::this_thread::yield();
  }
  for (;;) {
    state_.wait(from, std::memory_order_acquire);
    if (const int s = state_.load(std::memory_order_acquire); s != from) return s;
  }
}

void SideThread::loop() {
  for (int seen = kIdle;; seen = kDone) {
    if (await_change(seen) == kQuit) return;
    const auto t0 = std::chrono::steady_clock::now();
    try {
      (*job_)();
    } catch (...) {
      failure_ = std::current_exception();
    }
    busy_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ++jobs_;
    set(kDone);
  }
}

void SideThread::run(const std::function<void()>& side, const std::function<void()>& here) {
  job_ = &side;
  failure_ = nullptr;
  set(kWork);
  std::exception_ptr mine;
  try {
    here();
  } catch (...) {
    mine = std::current_exception();
  }
  await_change(kWork);  // kDone: the side thread waits for the next kWork or kQuit
  job_ = nullptr;
  if (mine) std::rethrow_exception(mine);
  if (failure_) std::rethrow_exception(failure_);
}

}  // namespace afada
