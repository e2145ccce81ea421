#pragma once
// Process-wide tuning of the C allocator for programs that run simulation after simulation.
//
// With glibc's defaults a block of more than ~128 kB (the floor field's cell blocks grow to a
// few MB over a laying run: photochromic/field.h) is a mapping of its own, returned to the
// system when freed, and freed heap memory beyond 128 kB is trimmed: every page of it then
// costs a page fault again in the next simulation. On the VM the project is measured on that
// was ~1 µs per robot-step of a laying swarm (bench_swarm: floor 7.0-7.1 µs with the C
// library's defaults, 6.1 with this setting). keep_freed_memory() makes the allocator serve
// such blocks from its heaps and keep freed memory for reuse, so a process holds its peak
// working set instead of giving it back between simulations. Results do not depend on it
// (only where memory comes from).
//
// It matters for simulations run on the main thread (the benchmarks; `habanero evaluate -j 1`:
// 20 AGGREGATION runs 6.03-6.20 s against 6.30-6.48 s): worker threads allocate from arenas of
// their own, which keep their memory already (`evaluate -j 2`, 40 runs: 6.32-6.44 s with it,
// 6.35-6.38 s without).
//
// The habanero program, the calibration tool and the benchmarks call it first thing in main();
// a program that embeds the library may call it too. Without glibc it does nothing.
namespace habanero::core {

/// Allocations below 32 MiB come from the allocator's heaps (not one mapping each), and up to
/// 256 MiB of freed memory at the top of a heap is kept. Returns false if the C library refused
/// a setting (nothing else changes).
bool keep_freed_memory();

}  // namespace habanero::core
