#include "render/alternate_frames.h"

#include <algorithm>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>

namespace stepmap {

// One renderer and the thread that renders its frames: `jobs` waiting, `busy` while one is being
// rendered, `results` of the finished ones not collected yet, oldest first.
struct AlternateFrames::Worker {
    struct Result {
        Status status;
        FrameStats stats;
    };
    Renderer* renderer = nullptr;
    std::mutex mutex;
    std::condition_variable changed;
    std::deque<Change> jobs;
    std::deque<Result> results;
    bool busy = false;
    bool quit = false;
    std::thread thread;

    void run() {
        std::unique_lock lock(mutex);
        for (;;) {
            changed.wait(lock, [&] { return quit || !jobs.empty(); });
            if (quit) return;
            Change change = std::move(jobs.front());
            jobs.pop_front();
            busy = true;
            lock.unlock();
            Status s = change ? change(*renderer) : Status{};
            if (s) s = renderer->renderFrame();
            Result result{std::move(s), renderer->stats()};
            lock.lock();
            busy = false;
            results.push_back(std::move(result));
            changed.notify_all();
        }
    }
};

AlternateFrames::AlternateFrames(std::vector<std::unique_ptr<Worker>> workers) : workers_(std::move(workers)) {}

Expected<std::unique_ptr<AlternateFrames>> AlternateFrames::create(const std::vector<Renderer*>& renderers) {
    if (renderers.empty()) return makeError("alternate frames need at least one renderer");
    for (size_t i = 0; i < renderers.size(); ++i) {
        if (!renderers[i]) return makeError("alternate frames: renderer " + std::to_string(i) + " is null");
        if (std::find(renderers.begin(), renderers.begin() + i, renderers[i]) != renderers.begin() + i)
            return makeError("alternate frames: renderer " + std::to_string(i) + " is given twice");
    }
    std::vector<std::unique_ptr<Worker>> workers;
    for (Renderer* r : renderers) {
        auto w = std::make_unique<Worker>();
        w->renderer = r;
        workers.push_back(std::move(w));
    }
    for (auto& w : workers) w->thread = std::thread([worker = w.get()] { worker->run(); });
    return std::unique_ptr<AlternateFrames>(new AlternateFrames(std::move(workers)));
}

AlternateFrames::~AlternateFrames() {
    for (auto& w : workers_) {
        {
            std::unique_lock lock(w->mutex);
            // The frames queued on the renderer run to their end: its state stays consistent.
            w->changed.wait(lock, [&] { return w->jobs.empty() && !w->busy; });
            w->quit = true;
        }
        w->changed.notify_all();
        w->thread.join();
    }
}

size_t AlternateFrames::size() const { return workers_.size(); }

void AlternateFrames::submit(Change change) {
    const size_t i = size_t((collected_ + pending_.size()) % workers_.size());
    Worker& w = *workers_[i];
    {
        std::lock_guard lock(w.mutex);
        w.jobs.push_back(std::move(change));
    }
    w.changed.notify_all();
    pending_.push_back(i);
}

Expected<AlternateFrames::Frame> AlternateFrames::wait() {
    if (pending_.empty()) return makeError("alternate frames: no frame in flight to wait for");
    const size_t i = pending_.front();
    pending_.pop_front();
    Worker& w = *workers_[i];
    std::unique_lock lock(w.mutex);
    w.changed.wait(lock, [&] { return !w.results.empty(); });
    Frame frame;
    frame.renderer = w.renderer;
    frame.index = collected_++;
    frame.status = std::move(w.results.front().status);
    frame.stats = std::move(w.results.front().stats);
    w.results.pop_front();
    return frame;
}

} // namespace stepmap
