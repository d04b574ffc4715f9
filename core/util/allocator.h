#pragma once
// How this process's malloc treats large blocks (docs/PERFORMANCE.md,
// "Large blocks stay in the process"). glibc serves a block above its mmap
// threshold (which grows to at most 32 MiB) with a fresh mapping of its own
// and unmaps it when it is freed, so the next block of that size is faulted
// in again page by page, each page zeroed by the kernel. Torch's convolutions
// allocate and free such blocks at every batch (a push prior's activations
// for 16 images of 150 x 150 are about 46 MB): training a push prior spent
// more time in page faults than in arithmetic, 75 samples a second against
// 620 with the blocks kept.

namespace pac {

// From the call on, every block comes from malloc's heaps, never from a
// mapping of its own, and a heap gives memory back to the system only when
// more than 1 GiB at its top is free: freed blocks are reused, and the
// process keeps about its peak of memory instead of returning it at once.
// Arithmetic is unchanged (the same operations on the same values). Once
// per process. PACSTUDIO_MALLOC=system, or a GLIBC_TUNABLES that sets any
// glibc.malloc tunable, is the user's choice: malloc is then left alone
// (`bench train-prior` measures both ways in one run).
void KeepLargeBlocksForReuse();
// Whether KeepLargeBlocksForReuse changed malloc in this process (false
// before it is called, and where the user chose otherwise).
bool KeepingLargeBlocks();

// Gives the free memory of every heap back to the system (glibc's
// malloc_trim): called where a phase that peaked has ended (a pipeline
// stage, a studio job), so that a process does not hold a training's peak
// through the hours of fine-tuning after it.
void ReturnFreeMemory();

}  // namespace pac
