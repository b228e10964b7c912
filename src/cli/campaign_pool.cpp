// The campaign's thread pool; see campaign_pool.hpp.
#include "campaign_pool.hpp"

#include <pthread.h>
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>

namespace flatquad::cli::campaign {

long long run_pool(const std::vector<long long>& indices, int jobs,
                   const std::function<void(long long)>& work, const std::atomic<bool>& stop,
                   const std::function<void()>& tick, double tick_seconds) {
  std::atomic<std::size_t> next{0};
  std::atomic<long long> completed{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex mutex;
  std::condition_variable finished;
  int running = 0;

  const auto worker = [&] {
    while (!stop.load() && !failed.load()) {
      const std::size_t k = next.fetch_add(1);
      if (k >= indices.size()) break;
      try {
        work(indices[k]);
        ++completed;
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!error) error = std::current_exception();
        failed = true;
      }
    }
    std::lock_guard<std::mutex> lock(mutex);
    --running;
    finished.notify_all();
  };

  const int n =
      std::max(1, std::min<int>(jobs, static_cast<int>(std::max<std::size_t>(indices.size(), 1))));
  std::vector<std::thread> threads;
  {
    // The threads inherit the mask: signals go to this thread, which keeps them unblocked.
    sigset_t block, previous;
    sigemptyset(&block);
    sigaddset(&block, SIGINT);
    sigaddset(&block, SIGTERM);
    sigaddset(&block, SIGHUP);
    ::pthread_sigmask(SIG_BLOCK, &block, &previous);
    running = n;
    try {
      for (int t = 0; t < n; ++t) threads.emplace_back(worker);
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex);
      running -= n - static_cast<int>(threads.size());
      failed = true;
      if (!error) error = std::current_exception();
    }
    ::pthread_sigmask(SIG_SETMASK, &previous, nullptr);
  }
  {
    std::unique_lock<std::mutex> lock(mutex);
    while (running > 0) {
      finished.wait_for(lock, std::chrono::duration<double>(tick_seconds));
      lock.unlock();
      if (tick) tick();
      lock.lock();
    }
  }
  for (auto& t : threads) t.join();
  if (error) std::rethrow_exception(error);
  return completed.load();
}

}  // namespace flatquad::cli::campaign
