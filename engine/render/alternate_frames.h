// Alternate-frame rendering: several renderers of one scene, each on a device of its own, take the
// frames in turn, each on a thread of its own, so that one frame's passes run while the frame
// before it is still being drawn.
//
// lavapipe runs one device's commands one after another on one queue thread and waits for all
// earlier work at every barrier, so during a frame the CPU's cores sit idle for part of the time
// (the draw's front end runs on one core, small dispatches do not fill both, hand-overs between
// threads wait for wake-ups). A second device (a second lavapipe context with its own threads)
// rendering the next frame meanwhile fills that time: for the deforming bunny at 800x600 on this
// project's 2-vCPU machine, about an eighth (N = 32) to a quarter (N = 64) more frames per second
// over six runs, a third in some single runs (docs/benchmarks.md). A real GPU
// overlaps frames by itself, so there the renderers only cost memory.
//
// Each frame is exactly the frame its renderer would draw alone: nothing carries over from one
// frame to the next but the state the caller sets (time, camera, light, material): what changes
// from frame to frame goes in each frame's `change`, what holds for all frames is set on every
// renderer before the first submit, and the images are those of one renderer.
// Each frame is shown later, though: with n renderers a frame is ready about n frame-times after
// it was submitted.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <vector>

#include "core/error.h"
#include "render/renderer.h"

namespace stepmap {

class AlternateFrames {
  public:
    // What a frame sets on its renderer before rendering (setTime, setCamera ...), on that
    // renderer's thread; an error fails the frame.
    using Change = std::function<Status(Renderer&)>;

    // Takes the renderers in turn: frame k goes to renderers[k % n]. They are not owned: they
    // must outlive this object, and the caller reads or changes one only while no frame is queued
    // or being rendered on it. At least one renderer, no renderer twice, each made on a
    // gpu::Context of its own (a context's queue and command pool are not shared between threads).
    static Expected<std::unique_ptr<AlternateFrames>> create(const std::vector<Renderer*>& renderers);
    // Waits for the frames queued or being rendered (their results are dropped) and stops the threads.
    ~AlternateFrames();
    AlternateFrames(const AlternateFrames&) = delete;
    AlternateFrames& operator=(const AlternateFrames&) = delete;

    // Queues the next frame on the next renderer in turn: on its thread, after the frames queued
    // on it before, `change` and then renderFrame(). Returns at once. Submitting at most size()
    // frames ahead of wait() keeps each renderer's last frame (its image, grid) readable when
    // wait() hands the frame back; further ahead, a renderer goes on to its next frame as soon as
    // it finishes one, so no device waits for another's frame to be collected, and only the
    // frame's status and statistics are kept.
    void submit(Change change);

    struct Frame {
        Renderer* renderer = nullptr; // the renderer that drew it
        Status status;                // the frame's change and renderFrame
        FrameStats stats;             // the renderer's statistics right after this frame
        uint64_t index = 0;           // the frame's number, counting submits from 0
    };
    // The oldest frame submitted and not collected yet, once it is done. An error when none is in
    // flight.
    Expected<Frame> wait();

    size_t size() const;
    // Frames submitted and not collected yet.
    size_t inFlight() const { return pending_.size(); }

  private:
    struct Worker;
    explicit AlternateFrames(std::vector<std::unique_ptr<Worker>> workers);
    std::vector<std::unique_ptr<Worker>> workers_;
    std::deque<size_t> pending_; // worker of each frame in flight, oldest first
    uint64_t collected_ = 0;
};

} // namespace stepmap
