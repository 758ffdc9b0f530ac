// Heap-allocation counting for the no-allocation test executables: alloc_counter.cpp interposes
// malloc, calloc and realloc (linked only into those executables, never with sanitizers, which
// interpose them too) and counts the calls made while g_counting is set.
// MORPHEUS_NOALLOC_TRAP=1 in the environment stops at the first counted allocation (run under gdb
// for its stack).
#pragma once

#include <atomic>

extern std::atomic<bool> g_counting;
extern std::atomic<long> g_allocations;
