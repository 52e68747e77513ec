#include "drivers/can/loopback.hpp"

#include <sys/eventfd.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <map>

namespace hilgate::can {

struct LoopbackBus::Shared {
    std::string name;
    std::mutex mutex;
    std::vector<LoopbackBus*> endpoints;
};

namespace {
std::mutex registry_mutex;
std::map<std::string, std::weak_ptr<LoopbackBus::Shared>, std::less<>> registry;

std::int64_t realtime_ns() {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(
               std::chrono::system_clock::now().time_since_epoch())
        .count();
}
}  // namespace

tl::expected<std::unique_ptr<LoopbackBus>, CanError> LoopbackBus::open(std::string_view bus_name,
                                                                       LoopbackSettings settings) {
    const int efd = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
    if (efd < 0) return tl::unexpected(CanError{CanErrc::io, errno});
    std::shared_ptr<Shared> bus;
    {
        std::lock_guard lock(registry_mutex);
        auto it = registry.find(bus_name);
        if (it != registry.end()) bus = it->second.lock();
        if (!bus) {
            bus = std::make_shared<Shared>();
            bus->name = std::string(bus_name);
            registry.insert_or_assign(std::string(bus_name), bus);
        }
    }
    std::unique_ptr<LoopbackBus> endpoint(new LoopbackBus(bus, settings, efd));
    std::lock_guard lock(bus->mutex);
    bus->endpoints.push_back(endpoint.get());
    return endpoint;
}

LoopbackBus::LoopbackBus(std::shared_ptr<Shared> bus, LoopbackSettings settings, int event_fd)
    : bus_(std::move(bus)),
      settings_(settings),
      event_fd_(event_fd),
      queue_(std::max<std::size_t>(1, settings.queue_capacity)) {}

LoopbackBus::~LoopbackBus() {
    {
        std::lock_guard lock(bus_->mutex);
        std::erase(bus_->endpoints, this);
    }
    ::close(event_fd_);
}

const std::string& LoopbackBus::name() const {
    return bus_->name;
}

void LoopbackBus::deliver(const CanFrame& frame) {
    std::lock_guard lock(mutex_);
    if (!frame.error && !filters_.empty() &&
        std::none_of(filters_.begin(), filters_.end(), [&](const CanFilter& f) { return matches(f, frame); }))
        return;
    if (size_ == queue_.size()) {
        ++counters_.rx_dropped;
        return;
    }
    queue_[(head_ + size_) % queue_.size()] = frame;
    if (size_++ == 0) {
        const std::uint64_t one = 1;
        [[maybe_unused]] auto n = ::write(event_fd_, &one, sizeof one);  // wakes epoll; cannot overflow at 1
    }
}

tl::expected<void, CanError> LoopbackBus::send(const CanFrame& frame) {
    if (!frame.error && !valid(frame)) return tl::unexpected(CanError{CanErrc::invalid_frame, 0});
    CanFrame stamped = frame;
    stamped.timestamp_ns = realtime_ns();
    std::lock_guard lock(bus_->mutex);
    for (LoopbackBus* endpoint : bus_->endpoints)
        if (endpoint != this || settings_.receive_own) endpoint->deliver(stamped);
    std::lock_guard own(mutex_);
    ++counters_.tx_frames;
    return {};
}

tl::expected<bool, CanError> LoopbackBus::receive(CanFrame& out) {
    std::lock_guard lock(mutex_);
    while (size_ > 0) {
        out = queue_[head_];
        head_ = (head_ + 1) % queue_.size();
        if (--size_ == 0) {
            std::uint64_t drained = 0;
            [[maybe_unused]] auto n = ::read(event_fd_, &drained, sizeof drained);
        }
        ++counters_.rx_sw_timestamps;
        if (!out.error) {
            ++counters_.rx_frames;
            return true;
        }
        apply_error_frame(out, state_, counters_.errors);
        if (settings_.deliver_error_frames) return true;
    }
    return false;
}

tl::expected<void, CanError> LoopbackBus::set_filters(std::span<const CanFilter> filters) {
    std::lock_guard lock(mutex_);
    filters_.assign(filters.begin(), filters.end());
    return {};
}

}  // namespace hilgate::can
