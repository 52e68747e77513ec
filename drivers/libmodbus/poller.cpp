#include "drivers/libmodbus/poller.hpp"

#include <sys/eventfd.h>

#include "drivers/libmodbus/link_worker.hpp"

namespace hilgate::modbus {

ModbusPoller::ModbusPoller(std::size_t queue_capacity)
    : queue_capacity_(queue_capacity), event_fd_(eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC)) {}

ModbusPoller::~ModbusPoller() {
    stop();
    workers_.clear();
    ::close(event_fd_);
}

tl::expected<std::uint32_t, std::string> ModbusPoller::add_device(DeviceSettings settings) {
    if (started_) return tl::unexpected(std::string("devices are added before start()"));
    if (settings.map.empty()) return tl::unexpected("device '" + settings.name + "' has no registers");
    if (settings.slave < 0 || settings.slave > 247)
        return tl::unexpected("device '" + settings.name + "': slave id must be 0..247");
    if (settings.period_ms == 0)
        return tl::unexpected("device '" + settings.name + "': period_ms must be > 0");
    auto blocks = plan_blocks(settings.map, settings.period_ms, settings.limits);
    if (!blocks) return tl::unexpected("device '" + settings.name + "': " + blocks.error());
    LinkWorker* worker = nullptr;
    for (auto& w : workers_)
        if (w->serves(settings.link)) worker = w.get();
    if (!worker) {
        workers_.push_back(std::make_unique<LinkWorker>(settings.link, event_fd_, queue_capacity_));
        worker = workers_.back().get();
    }
    const std::uint32_t local = worker->add(std::move(settings), std::move(*blocks));
    const auto global = static_cast<std::uint32_t>(devices_.size());
    worker->set_global_index(local, global);
    devices_.push_back({worker, local});
    return global;
}

void ModbusPoller::start() {
    if (started_) return;
    started_ = true;
    for (auto& w : workers_) {
        queues_.push_back(&w->results());
        w->start();
    }
}

void ModbusPoller::stop() {
    for (auto& w : workers_) w->stop();
}

tl::expected<void, std::string> ModbusPoller::write(std::uint32_t device, std::string_view name,
                                                    double value) {
    if (device >= devices_.size()) return tl::unexpected(std::string("no such device"));
    const auto& ref = devices_[device];
    const auto& map = ref.worker->settings(ref.local).map;
    for (std::uint32_t i = 0; i < map.size(); ++i) {
        if (map[i].name != name) continue;
        if (map[i].table == Table::input || map[i].table == Table::discrete ||
            map[i].type == ValueType::string)
            return tl::unexpected("'" + std::string(name) + "' is not writable");
        if (!ref.worker->enqueue_write({ref.local, i, value}))
            return tl::unexpected(std::string("write queue full"));
        return {};
    }
    return tl::unexpected("no register '" + std::string(name) + "'");
}

DeviceCounters ModbusPoller::counters(std::uint32_t device) const {
    return devices_.at(device).worker->counters(devices_.at(device).local);
}
const DeviceSettings& ModbusPoller::device(std::uint32_t device) const {
    return devices_.at(device).worker->settings(devices_.at(device).local);
}
std::size_t ModbusPoller::device_count() const {
    return devices_.size();
}

}  // namespace hilgate::modbus
