// The one worker pool of the experiments: fn(i) for every i in [0, n) on up to `threads`
// threads (the calling thread is one of them), each taking the next index as it frees up.
// The first exception stops the hand-out of new indices and is rethrown once every thread
// has stopped, so a failing item never terminates the process from a worker thread.
// `worker` (0 .. threads-1) names the thread running i, for per-thread state (a game, a
// buffer); results must not depend on which thread ran which index.
#pragma once

#include <functional>

namespace assistopt::core {

void ParallelFor(int n, int threads, const std::function<void(int i, int worker)>& fn);

}  // namespace assistopt::core
