#pragma once
// The bridge engine: one event loop driving every bus, the truth and sensor models on a model tick, and the
// validate -> correct -> republish pipeline per parameter. `hilgate run` and `hilgate demo` are this engine
// with different configurations.
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "bridge/config/bridge_config.hpp"
#include "bridge/engine/a429_port.hpp"
#include "bridge/engine/bus_port.hpp"
#include "bridge/engine/campaign.hpp"
#include "bridge/engine/channel.hpp"
#include "bridge/engine/event_loop.hpp"
#include "bridge/engine/model_set.hpp"
#include "bridge/engine/modbus_port.hpp"
#include "bridge/engine/observer.hpp"
#include "bridge/engine/references.hpp"
#include "bridge/engine/stimuli.hpp"
#include "bridge/engine/summary.hpp"
#include "drivers/gpiod/gpio_backend.hpp"

namespace hilgate::engine {

struct RunOptions {
    bool live_status = true;   // refresh a terminal table while running
    double duration_s = -1;    // overrides [bench] duration_s when >= 0
    double speed = -1;         // overrides [bench] speed when > 0
    bool open_devices = true;  // false: build and check everything, open nothing (hilgate check)
    gpio::GpioBackend* gpio_backend = nullptr;  // null: libgpiod (tests pass a fake backend)
};

class Engine final : private PortHost {
public:
    Engine(const config::BridgeConfig& config, RunOptions options);
    ~Engine();

    void run();  // until the duration ends or SIGINT / SIGTERM
    // Called at [bench] status_rate_hz while running (the live terminal table).
    void on_status(std::function<void()> f) { status_printer_ = std::move(f); }
    // Runs `f` on the engine's thread at the next loop turn; callable from any thread (MQTT commands).
    void post(std::function<void()> f);
    // Recorders and publishers; not owned; called on the frame path (see observer.hpp).
    void add_observer(RunObserver* o) {
        observers_.push_back(o);
        frames_wanted_ = frames_wanted_ || o->wants_frames();
    }
    const std::vector<RunObserver*>& observers() const { return observers_; }
    // Ends the run at the next loop turn, as the duration would (from the engine's thread; else post() it).
    void request_stop() { loop_.stop(); }

    // What happened, for the status view, the summary and the record.
    double now_s() const { return now_s_; }
    const config::BridgeConfig& config() const { return *config_; }
    const std::vector<Channel>& channels() const { return channels_; }
    const std::vector<HealthEvent>& events() const { return events_; }
    // Every bus, in configuration order (BusPort::index()); the typed views are for kind-specific reports.
    const std::vector<std::unique_ptr<BusPort>>& ports() const { return ports_; }
    const std::vector<A429Port*>& a429_ports() const { return a429_; }
    const std::vector<ModbusServerPort*>& modbus_servers() const { return modbus_; }
    const Campaign& campaign() const { return *campaign_; }
    const Stimuli& stimuli() const { return *stimuli_; }
    Campaign& campaign_for_control() { return *campaign_; }
    bool interrupted() const { return loop_.stopped_by_signal(); }
    std::uint64_t late_ticks() const { return late_ticks_; }
    std::uint64_t model_steps() const { return refs_->steps(); }
    std::uint64_t held_ticks() const { return held_ticks_; }  // ticks that waited for emulated words in flight

private:
    struct Emulated {
        std::size_t parameter;
        BusPort* port;
        double period_s;  // 0: every model tick
        double next_s;
    };
    // PortHost
    double clock_s() const override;
    double speed() const override { return speed_; }
    void on_measurement(std::size_t parameter, const Measurement& m) override;
    bool wants_frames() const override { return frames_wanted_; }
    void on_frame(const FrameRecord& f) override;
    void on_event(std::string_view name) override;

    void open_ports(const RunOptions& options);
    BusPort& port_of(const config::Binding& b) const;
    void publish(std::size_t parameter, const Decision& d);
    void report_events();
    void refresh_fault_windows();
    void report_faults();
    void model_tick(std::uint64_t expirations);
    bool emulated_words_in_flight() const;
    void emulate_sensors();

    const config::BridgeConfig* config_;
    RunOptions options_;
    EventLoop loop_;
    std::unique_ptr<References> refs_;
    std::unique_ptr<Campaign> campaign_;
    std::unique_ptr<Stimuli> stimuli_;  // destroyed (safe state sent) before the ports and the loop
    std::vector<Channel> channels_;
    std::vector<std::unique_ptr<BusPort>> ports_;
    std::vector<A429Port*> a429_;
    std::vector<ModbusServerPort*> modbus_;
    std::vector<std::vector<BusPort*>> publishers_;  // per parameter
    std::vector<Emulated> emulated_;
    std::vector<HealthEvent> events_;
    double speed_ = 1, duration_s_ = 0, model_dt_s_ = 0.01, now_s_ = 0;
    std::int64_t tick_ns_ = 0;
    std::uint64_t late_ticks_ = 0, held_ticks_ = 0;
    std::function<void()> status_printer_;
    std::vector<RunObserver*> observers_;
    bool frames_wanted_ = false;  // an observer takes raw frames (RunObserver::wants_frames)
    std::unique_ptr<class ControlServer> control_;
    std::size_t events_reported_ = 0;
    std::vector<bool> fault_active_;
    std::mutex posted_mutex_;
    std::vector<std::function<void()>> posted_;
    int post_fd_ = -1;  // eventfd: posted work waits
    std::vector<FaultWindow> windows_;  // cached at campaign revision windows_revision_
    std::uint64_t windows_revision_ = ~std::uint64_t{0};
};

// The engine's run so far against its campaign (the summary printed and recorded at the end).
Summary summarise(const Engine& e);

}  // namespace hilgate::engine
