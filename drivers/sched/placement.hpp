#pragma once
// Where hilgate's threads run, from the [bench] keys frame_path_cpus, worker_cpus and frame_path_priority.
// A bench PC keeps the frame path (the event loop: frames in, decisions, frames out) on a core of its own,
// away from the worker threads: the recorder's writer, MQTT, and the Modbus link workers and servers.
// `hilgate run` checks the lists and sets the workers' CPUs before it starts any thread; each worker calls
// enter_worker_thread() first; the frame path pins itself before the loop runs.
#include <pthread.h>

#include <span>
#include <string>
#include <tl/expected.hpp>
#include <vector>

namespace hilgate::sched {

// The CPUs the calling thread may run on now (at start-up: the process's, as taskset or a cpuset leave it).
std::vector<int> this_thread_cpus();

// Every CPU of `cpus` is one the calling thread may use; the error names the others and the CPUs online.
tl::expected<void, std::string> check_cpus(std::span<const int> cpus);

// Pins the calling thread to `cpus`; empty leaves it where it is.
tl::expected<void, std::string> pin_this_thread(std::span<const int> cpus);

// SCHED_FIFO at `priority` (1..99) for the calling thread; 0 leaves its scheduling as it is.
tl::expected<void, std::string> set_fifo_priority(int priority);

// A policy without a realtime priority (SCHED_OTHER, SCHED_IDLE) for `thread`.
void set_policy(pthread_t thread, int policy);

// The worker threads' CPUs (empty: any), set once before the first worker starts.
void set_worker_cpus(std::vector<int> cpus);

// Called first by every worker thread: names it (top -H, ps -L, perf; at most 15 characters), puts it on
// the worker CPUs and at normal scheduling (a thread started by a SCHED_FIFO frame path inherits FIFO).
void enter_worker_thread(const char* name);

}  // namespace hilgate::sched
