#pragma once
// GPIO discretes as a bridge bus (kind = "gpio"): the bus table is a [gpio] section (bridge/gpio/
// gpio_config.hpp: [[bus.input]], [[bus.output]], [[bus.pulse]]). An input is a 0/1 parameter source
// (`source = { bus = "discretes", input = "wow" }`), its triggers are named events that start
// event-triggered faults (`event = "touchdown"`), and outputs follow the campaign's faults (by fault name,
// "drift baro.altitude_m", or by target, "baro.altitude_m"): a relay that cuts a sensor's power.
#include <memory>
#include <vector>

#include "bridge/engine/bus_port.hpp"
#include "bridge/gpio/clock.hpp"
#include "bridge/gpio/gpio_io.hpp"

namespace hilgate::engine {

class GpioPort final : public BusPort, private gpio::GpioSink {
public:
    // `backend` is libgpiod's when null (tests pass a fake one); nothing is opened with open_devices false.
    GpioPort(const config::BusConfig& bus, std::uint16_t index, bool open_devices, gpio::GpioBackend* backend);
    ~GpioPort() override;

    Intervals bind_input(std::size_t parameter, const config::ParameterConfig& p, const config::Binding& b) override;
    void start() override;
    void attach(EventLoop& loop, PortHost& host) override;
    void publish(std::size_t, const Decision&, validate::Health) override {}
    void flush() override;  // re-arms the deadline timer when the next debounce / pulse deadline moved
    void on_fault(std::string_view name, std::string_view target, bool active) override;
    std::string describe() const override;
    void counters(std::vector<NamedCounter>& out) const override;

    const gpio::GpioIo* io() const { return io_.get(); }

private:
    void on_sample(const gpio::DiscreteSample& sample) override;
    void on_trigger(const gpio::TriggerEvent& trigger) override;
    void on_error(const gpio::GpioError& error) override;

    bool open_;
    gpio::GpioConfig gpio_;
    std::unique_ptr<gpio::GpioBackend> own_backend_;
    gpio::GpioBackend* backend_;
    gpio::MonotonicClock clock_;
    std::unique_ptr<gpio::GpioIo> io_;
    std::vector<std::optional<std::size_t>> parameter_of_input_;  // per gpio_.inputs
    std::uint64_t events_ = 0, errors_ = 0;
    PortHost* host_ = nullptr;
    int timer_fd_ = -1;  // a timerfd at the next deadline (absolute CLOCK_MONOTONIC), when any are configured
    std::optional<gpio::Timestamp> armed_;
};

}  // namespace hilgate::engine
