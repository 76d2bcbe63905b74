#include "gv/worker_pool.hpp"

#include <algorithm>
#include <utility>

namespace gv {

WorkerPool::WorkerPool(unsigned threads) {
    if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
    for (unsigned i = 1; i < threads; ++i) threads_.emplace_back([this] { workerLoop(); });
}

WorkerPool::~WorkerPool() {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        quit_ = true;
    }
    wake_.notify_all();
    for (std::thread& t : threads_) t.join();
}

void WorkerPool::runJobs() {
    while (!stop_.load(std::memory_order_relaxed)) {
        const size_t i = next_.fetch_add(1);
        if (i >= count_) break;
        try {
            if (!(*fn_.load())(i)) stop_.store(true);
        } catch (...) {
            stop_.store(true);
            std::lock_guard<std::mutex> lock(mutex_);
            if (!error_) error_ = std::current_exception();
        }
    }
}

void WorkerPool::workerLoop() {
    uint64_t seen = 0;
    for (;;) {
        {
            std::unique_lock<std::mutex> lock(mutex_);
            wake_.wait(lock, [&] { return quit_ || generation_ != seen; });
            if (quit_) return;
            seen = generation_;
            ++busy_;
        }
        runJobs();
        {
            std::lock_guard<std::mutex> lock(mutex_);
            --busy_;
        }
        done_.notify_all();
    }
}

void WorkerPool::parallelFor(size_t count, const std::function<bool(size_t)>& fn) {
    if (count == 0) return;
    {
        std::lock_guard<std::mutex> lock(mutex_);
        fn_ = &fn;
        count_ = count;
        next_ = 0;
        stop_ = false;
        error_ = nullptr;
        ++generation_;
    }
    wake_.notify_all();
    runJobs();
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [&] { return busy_ == 0; });
    // A worker that wakes only now (busy_ was 0 without it) finds count_ == 0 and leaves without
    // touching fn_, which dies with this call.
    count_ = 0;
    if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
}

} // namespace gv
