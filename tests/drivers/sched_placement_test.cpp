// Thread placement on this machine's real scheduler: each case runs on a thread of its own, so the test
// runner's own CPUs and policy stay as they were.
#include <doctest/doctest.h>
#include <pthread.h>
#include <sched.h>

#include <string>
#include <thread>
#include <vector>

#include "drivers/sched/placement.hpp"

using namespace hilgate;

namespace {

template <class F>
void on_a_thread(F f) {
    std::thread t(f);
    t.join();
}

int policy_of_this_thread() {
    int policy = -1;
    sched_param p{};
    pthread_getschedparam(pthread_self(), &policy, &p);
    return policy;
}

}  // namespace

TEST_CASE(
    "pin_this_thread moves the thread to the CPU asked for; check_cpus refuses CPUs this machine lacks") {
    const auto all = sched::this_thread_cpus();
    REQUIRE_FALSE(all.empty());
    on_a_thread([&] {
        const std::vector<int> last{all.back()};
        REQUIRE(sched::check_cpus(last));
        REQUIRE(sched::pin_this_thread(last));
        CHECK(sched::this_thread_cpus() == last);
        CHECK(sched::pin_this_thread({}));  // empty: left where it is
        CHECK(sched::this_thread_cpus() == last);
    });
    const auto missing = sched::check_cpus(std::vector{all.back() + 1, 1023});
    REQUIRE_FALSE(missing);
    CHECK(missing.error().find("CPU " + std::to_string(all.back() + 1)) != std::string::npos);
    CHECK(missing.error().find("online") != std::string::npos);
    CHECK(sched::this_thread_cpus() == all);
}

TEST_CASE(
    "enter_worker_thread names the thread, puts it on the worker CPUs and leaves an inherited SCHED_FIFO") {
    const auto all = sched::this_thread_cpus();
    sched::set_worker_cpus({all.front()});
    on_a_thread([&] {
        // A frame path at SCHED_FIFO starting a worker: the worker inherits FIFO until it enters. Without
        // CAP_SYS_NICE the frame path cannot be FIFO, and the refusal must say what is missing.
        const auto fifo = sched::set_fifo_priority(10);
        if (!fifo) CHECK(fifo.error().find("CAP_SYS_NICE") != std::string::npos);
        std::thread worker([&] {
            CHECK(policy_of_this_thread() == (fifo ? SCHED_FIFO : SCHED_OTHER));
            sched::enter_worker_thread("hg-test-worker");
            char name[16] = {};
            pthread_getname_np(pthread_self(), name, sizeof name);
            CHECK(std::string(name) == "hg-test-worker");
            CHECK(policy_of_this_thread() == SCHED_OTHER);
            CHECK(sched::this_thread_cpus() == std::vector{all.front()});
        });
        worker.join();
    });
    sched::set_worker_cpus({});
}
