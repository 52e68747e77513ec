#include "drivers/sched/placement.hpp"

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>

#include "drivers/sched/cpu_list.hpp"

namespace hilgate::sched {

namespace {

std::vector<int>& worker_cpus() {
    static std::vector<int> cpus;  // written before any worker starts, read-only afterwards
    return cpus;
}

std::string online_cpus() {
    std::ifstream f("/sys/devices/system/cpu/online");
    std::string list;
    return std::getline(f, list) ? list : "?";
}

cpu_set_t set_of(std::span<const int> cpus) {
    cpu_set_t set;
    CPU_ZERO(&set);
    for (int c : cpus) CPU_SET(c, &set);
    return set;
}

}  // namespace

std::vector<int> this_thread_cpus() {
    cpu_set_t set;
    CPU_ZERO(&set);
    std::vector<int> cpus;
    if (sched_getaffinity(0, sizeof set, &set) != 0) return cpus;
    for (int c = 0; c < CPU_SETSIZE; ++c)
        if (CPU_ISSET(c, &set)) cpus.push_back(c);
    return cpus;
}

tl::expected<void, std::string> check_cpus(std::span<const int> cpus) {
    const auto usable = this_thread_cpus();
    std::vector<int> missing;
    for (int c : cpus)
        if (std::find(usable.begin(), usable.end(), c) == usable.end()) missing.push_back(c);
    if (missing.empty()) return {};
    return tl::unexpected("CPU " + to_cpu_list(missing) + " is not usable here (online: " + online_cpus() +
                          "; this process may use " + to_cpu_list(usable) + ")");
}

tl::expected<void, std::string> pin_this_thread(std::span<const int> cpus) {
    if (cpus.empty()) return {};
    const cpu_set_t set = set_of(cpus);
    if (sched_setaffinity(0, sizeof set, &set) == 0) return {};
    return tl::unexpected("CPU " + to_cpu_list(cpus) + ": " + std::strerror(errno));
}

tl::expected<void, std::string> set_fifo_priority(int priority) {
    if (priority <= 0) return {};
    const sched_param param{priority};
    const int e = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
    if (e == 0) return {};
    if (e == EPERM)
        return tl::unexpected("SCHED_FIFO " + std::to_string(priority) +
                              " is not permitted: run as root, give the binary CAP_SYS_NICE (setcap "
                              "cap_sys_nice+ep), or raise rtprio in /etc/security/limits.conf");
    return tl::unexpected("SCHED_FIFO " + std::to_string(priority) + ": " + std::strerror(e));
}

void set_policy(pthread_t thread, int policy) {
    const sched_param param{};
    pthread_setschedparam(thread, policy, &param);
}

void set_worker_cpus(std::vector<int> cpus) {
    worker_cpus() = std::move(cpus);
}

void enter_worker_thread(const char* name) {
    pthread_setname_np(pthread_self(), name);  // longer than 15 characters: ERANGE, the name stays
    int policy = SCHED_OTHER;
    sched_param param{};
    if (pthread_getschedparam(pthread_self(), &policy, &param) == 0 && policy != SCHED_OTHER)
        set_policy(pthread_self(), SCHED_OTHER);
    if (!worker_cpus().empty()) (void)pin_this_thread(worker_cpus());  // checked by `hilgate run` at start-up
}

}  // namespace hilgate::sched
