#pragma once
// The studio's long background jobs (training a prior, fine-tuning, an
// evaluation, the hard-environment scan) yield the processor to the GUI
// and the simulation: on a machine of few cores a job that takes a whole
// core otherwise halves the frame rate (docs/PERFORMANCE.md, the soak).

namespace pac {

// Lowers the calling thread's scheduling priority to nice 19 (Linux's
// niceness is per thread; threads it creates from now on inherit it, torch's
// and the worker pool's). The job still takes every idle cycle; when the GUI
// wants a core it mostly waits. Best effort: a failure changes nothing and is
// not an error.
void LowerThisThreadsPriority();

}  // namespace pac
