#include "bridge/engine/event_loop.hpp"

#include <csignal>
#include <pthread.h>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <stdexcept>
#include <string>
#include <sys/epoll.h>
#include <sys/signalfd.h>
#include <sys/timerfd.h>
#include <unistd.h>

namespace hilgate::engine {

namespace {
[[noreturn]] void fail(const char* what) { throw std::runtime_error(std::string(what) + ": " + std::strerror(errno)); }
}  // namespace

std::int64_t monotonic_ns() {
    timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1'000'000'000LL + ts.tv_nsec;
}

std::int64_t realtime_ns() {
    timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return ts.tv_sec * 1'000'000'000LL + ts.tv_nsec;
}

EventLoop::EventLoop() : epoll_(epoll_create1(EPOLL_CLOEXEC)) {
    if (epoll_ < 0) fail("epoll_create1");
}

EventLoop::~EventLoop() {
    for (int fd : owned_fds_) close(fd);
    close(epoll_);
}

void EventLoop::add(int fd, std::uint32_t events, Handler handler) {
    auto entry = std::make_unique<Entry>(Entry{fd, std::move(handler)});
    epoll_event ev{};
    ev.events = events;
    ev.data.ptr = entry.get();
    if (epoll_ctl(epoll_, EPOLL_CTL_ADD, fd, &ev) != 0) fail("epoll_ctl(ADD)");
    entries_.push_back(std::move(entry));
}

void EventLoop::remove(int fd) {
    epoll_ctl(epoll_, EPOLL_CTL_DEL, fd, nullptr);
    // The entry stays allocated until the loop ends: an event for it may already sit in the current batch.
    for (auto& e : entries_)
        if (e->fd == fd) e->handler = [](std::uint32_t) {};
}

void EventLoop::every(std::int64_t period_ns, std::function<void(std::uint64_t)> handler) {
    const int fd = timerfd_create(CLOCK_MONOTONIC, TFD_NONBLOCK | TFD_CLOEXEC);
    if (fd < 0) fail("timerfd_create");
    owned_fds_.push_back(fd);
    itimerspec spec{};
    spec.it_interval.tv_sec = period_ns / 1'000'000'000LL;
    spec.it_interval.tv_nsec = period_ns % 1'000'000'000LL;
    spec.it_value = spec.it_interval;
    if (timerfd_settime(fd, 0, &spec, nullptr) != 0) fail("timerfd_settime");
    add(fd, EPOLLIN, [fd, handler = std::move(handler)](std::uint32_t) {
        std::uint64_t expirations = 0;
        if (read(fd, &expirations, sizeof expirations) == sizeof expirations && expirations > 0) handler(expirations);
    });
}

namespace {
sigset_t stop_signals() {
    sigset_t mask;
    sigemptyset(&mask);
    sigaddset(&mask, SIGINT);
    sigaddset(&mask, SIGTERM);
    return mask;
}
}  // namespace

void EventLoop::block_stop_signals() {
    const sigset_t mask = stop_signals();
    if (pthread_sigmask(SIG_BLOCK, &mask, nullptr) != 0) fail("pthread_sigmask");
}

void EventLoop::stop_on_signals() {
    block_stop_signals();
    const sigset_t mask = stop_signals();
    const int fd = signalfd(-1, &mask, SFD_NONBLOCK | SFD_CLOEXEC);
    if (fd < 0) fail("signalfd");
    owned_fds_.push_back(fd);
    add(fd, EPOLLIN, [this, fd](std::uint32_t) {
        signalfd_siginfo info;
        while (read(fd, &info, sizeof info) == sizeof info) {
            signalled_ = true;
            running_ = false;
        }
    });
}

void EventLoop::run() {
    running_ = true;
    epoll_event events[64];
    while (running_) {
        const int n = epoll_wait(epoll_, events, 64, 1000);
        if (n < 0) {
            if (errno == EINTR) continue;
            fail("epoll_wait");
        }
        for (int i = 0; i < n && running_; ++i) static_cast<Entry*>(events[i].data.ptr)->handler(events[i].events);
        if (after_dispatch_) after_dispatch_();
    }
}

}  // namespace hilgate::engine
