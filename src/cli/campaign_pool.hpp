// The thread pool of flatquad-campaign: `jobs` threads take the next index of a list until it
// is exhausted or a stop is requested (SIGINT); runs already started finish. The calling
// thread keeps the signals and reports progress meanwhile.
#pragma once

#include <atomic>
#include <functional>
#include <vector>

namespace flatquad::cli::campaign {

/// Calls work(indices[k]) for every k, on `jobs` threads (at least 1), each index once, in the
/// order they are taken. Stops taking indices once `stop` is true. The worker threads block
/// SIGINT, SIGTERM and SIGHUP, so those reach the calling thread. `tick` runs on the calling
/// thread about every `tick_seconds` while work is in flight. The first exception thrown by
/// `work` stops the pool and is rethrown here once every thread has finished. Returns the
/// number of indices whose work completed.
long long run_pool(const std::vector<long long>& indices, int jobs,
                   const std::function<void(long long)>& work, const std::atomic<bool>& stop,
                   const std::function<void()>& tick, double tick_seconds = 0.2);

}  // namespace flatquad::cli::campaign
