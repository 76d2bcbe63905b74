// A fixed pool of worker threads for CPU producers. parallelFor hands out indices in order
// from a shared counter, so the first jobs (highest priority) start first.
#pragma once

#include <atomic>
#include <condition_variable>
#include <exception>
#include <cstddef>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace gv {

class WorkerPool {
public:
    explicit WorkerPool(unsigned threads);  // 0 = hardware concurrency
    ~WorkerPool();
    WorkerPool(const WorkerPool&) = delete;
    WorkerPool& operator=(const WorkerPool&) = delete;

    // Runs fn(i) for i in [0, count); the calling thread works too. Returns when all calls have
    // returned. `fn` returning false stops handing out further indices (a spent time budget):
    // the caller records which indices it completed. An exception from `fn` also stops the
    // hand-out; the first one is rethrown here once every call has returned.
    void parallelFor(size_t count, const std::function<bool(size_t)>& fn);
    unsigned threadCount() const { return unsigned(threads_.size()) + 1; }

private:
    void workerLoop();
    void runJobs();

    std::vector<std::thread> threads_;
    std::mutex mutex_;
    std::condition_variable wake_, done_;
    std::atomic<const std::function<bool(size_t)>*> fn_{nullptr};
    std::atomic<size_t> count_{0};
    std::atomic<size_t> next_{0};
    std::atomic<bool> stop_{false};
    std::exception_ptr error_;  // first exception of the current parallelFor (guarded by mutex_)
    unsigned busy_ = 0;
    uint64_t generation_ = 0;
    bool quit_ = false;
};

} // namespace gv
