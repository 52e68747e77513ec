#include <doctest/doctest.h>

#include <string>
#include <vector>

#include "bridge/gpio/fake_gpio.hpp"
#include "bridge/gpio/gpio_io.hpp"

using namespace hilgate::gpio;
using namespace std::chrono_literals;

namespace {

struct Recorder final : GpioSink {
    struct Sample {
        std::string parameter;
        int value;
        Timestamp t;
    };
    struct Trigger {
        std::string name;
        Edge edge;
        Timestamp t;
    };
    std::vector<Sample> samples;
    std::vector<Trigger> triggers;
    std::vector<std::string> errors;
    void on_sample(const DiscreteSample& s) override {
        samples.push_back({std::string(s.parameter), s.value, s.t_capture});
    }
    void on_trigger(const TriggerEvent& t) override {
        triggers.push_back({std::string(t.name), t.edge, t.t});
    }
    void on_error(const GpioError& e) override { errors.push_back(e.message); }
};

FakeGpioBackend bench() {
    FakeGpioBackend fake;
    fake.add_chip("gpiochip0", "pinctrl-test", {"WOW", "CAMPAIGN", "ADC_POWER", "FAULT_LAMP", "SYNC"});
    return fake;
}

InputConfig weight_on_wheels() {
    // Active-low switch to ground with a pull-up, 5 ms debounce; touchdown and lift-off are triggers.
    return InputConfig{"wow",         {"gpiochip0", "WOW"},
                       Bias::pull_up, true,
                       5ms,           {{"touchdown", Edge::rising}, {"liftoff", Edge::falling}}};
}

}  // namespace

TEST_CASE("gpio io: a bouncing weight-on-wheels switch becomes one sample and one trigger") {
    auto fake = bench();
    ManualClock clock(1s);
    GpioConfig config;
    config.inputs.push_back(weight_on_wheels());
    auto io = GpioIo::open(fake, clock, config);
    REQUIRE(io);
    Recorder rec;
    (*io)->start(rec);
    REQUIRE(rec.samples.size() == 1);  // the initial level
    CHECK(rec.samples[0].value == 0);  // pulled up, active-low: in the air
    REQUIRE((*io)->event_sources().size() == 1);

    fake.drive("gpiochip0", 0, 0, 2000ms);  // contact closes (electrically low)
    fake.drive("gpiochip0", 0, 1, 2001ms);  // bounce
    fake.drive("gpiochip0", 0, 0, 2002ms);
    clock.set(2003ms);
    (*io)->on_readable(0, rec);
    CHECK(rec.samples.size() == 1);
    REQUIRE((*io)->next_deadline());
    CHECK(*(*io)->next_deadline() == 2007ms);
    clock.set(2007ms);
    (*io)->on_time(rec);
    REQUIRE(rec.samples.size() == 2);
    CHECK(rec.samples[1].value == 1);
    CHECK(rec.samples[1].t == 2002ms);
    REQUIRE(rec.triggers.size() == 1);
    CHECK(rec.triggers[0].name == "touchdown");
    CHECK(rec.triggers[0].t == 2002ms);
    CHECK(*(*io)->input_level("wow") == 1);
    const auto* c = (*io)->input_counters("wow");
    CHECK(c->edges == 3);
    CHECK(c->rejected_bounces == 1);
    CHECK(c->missed_edges == 0);

    fake.drive("gpiochip0", 0, 1, 9s);  // lift-off
    clock.set(9100ms);
    (*io)->poll_inputs(rec);  // the window closed before we read: accepted at the next edge or tick
    (*io)->on_time(rec);
    REQUIRE(rec.triggers.size() == 2);
    CHECK(rec.triggers[1].name == "liftoff");
    CHECK(rec.triggers[1].t == 9s);
}

TEST_CASE("gpio io: a lost edge is counted, not hidden") {
    auto fake = bench();
    ManualClock clock(0s);
    GpioConfig config;
    config.inputs.push_back(InputConfig{"campaign", {"gpiochip0", "1"}, Bias::pull_down, false, 0ns, {}});
    auto io = *GpioIo::open(fake, clock, config);
    Recorder rec;
    io->start(rec);
    for (int i = 1; i <= 17; ++i)
        fake.drive("gpiochip0", 1, i % 2, std::chrono::milliseconds(i));  // 17th dropped
    io->poll_inputs(rec);
    fake.drive("gpiochip0", 1, 0, 50ms);  // the kernel reports falling after falling
    io->poll_inputs(rec);
    CHECK(io->input_counters("campaign")->missed_edges == 1);
    CHECK(io->input_counters("campaign")->edges == 17);
    CHECK(*io->input_level("campaign") == 0);
}

TEST_CASE("gpio io: a relay and a fault lamp follow the fault schedule") {
    auto fake = bench();
    ManualClock clock(0s);
    GpioConfig config;
    // The relay powers the air data computer at rest; the adc_power_loss fault opens it.
    config.outputs.push_back(OutputConfig{
        "adc_relay", {"gpiochip0", "ADC_POWER"}, 1, false, Drive::push_pull, {"adc_power_loss"}, false});
    // The lamp is wired active-low and lights while any fault is active.
    config.outputs.push_back(
        OutputConfig{"fault_lamp", {"gpiochip0", "FAULT_LAMP"}, 0, true, Drive::push_pull, {}, true});
    auto io = *GpioIo::open(fake, clock, config);
    Recorder rec;
    io->start(rec);
    const auto& relay = fake.line("gpiochip0", 2);
    const auto& lamp = fake.line("gpiochip0", 3);
    CHECK(relay.physical == 1);
    CHECK(lamp.physical == 1);  // off, active-low

    io->set_fault_active("pitot_block", true, rec);
    CHECK(relay.physical == 1);
    CHECK(lamp.physical == 0);  // lit
    io->set_fault_active("adc_power_loss", true, rec);
    CHECK(relay.physical == 0);
    io->set_fault_active("pitot_block", false, rec);
    CHECK(lamp.physical == 0);  // adc_power_loss still active
    io->set_fault_active("adc_power_loss", false, rec);
    CHECK(relay.physical == 1);
    CHECK(lamp.physical == 1);
    CHECK(relay.written == std::vector<int>{1, 0, 1});  // written only on change
    CHECK(lamp.written == std::vector<int>{1, 0, 1});
    CHECK(io->output_counters("adc_relay")->writes == 2);
    const auto rows = io->status();
    REQUIRE(rows.size() == 2);
    CHECK(rows[1].name == "fault_lamp");
    CHECK(rows[1].kind == GpioLineStatus::Kind::output);
    CHECK(rows[1].level == 0);
    CHECK(rows[1].output.writes == 2);
}

TEST_CASE("gpio io: a held command overrides the schedule, then hands back") {
    auto fake = bench();
    ManualClock clock(10s);
    GpioConfig config;
    config.outputs.push_back(OutputConfig{
        "adc_relay", {"gpiochip0", "ADC_POWER"}, 1, false, Drive::push_pull, {"adc_power_loss"}, false});
    auto io = *GpioIo::open(fake, clock, config);
    Recorder rec;
    io->start(rec);
    REQUIRE(io->command("adc_relay", 0, 2s));
    CHECK(*io->output_level("adc_relay") == 0);
    io->set_fault_active("adc_power_loss", false, rec);
    CHECK(*io->output_level("adc_relay") == 0);  // the command wins while it lasts
    REQUIRE(io->next_deadline());
    CHECK(*io->next_deadline() == 12s);
    clock.set(12s);
    io->on_time(rec);
    CHECK(*io->output_level("adc_relay") == 1);
    REQUIRE(io->command("adc_relay", 0));
    REQUIRE(io->release("adc_relay"));
    CHECK(*io->output_level("adc_relay") == 1);
    CHECK_FALSE(io->command("no_such_output", 1));
}

TEST_CASE("gpio io: a 1 Hz sync pulse, driven from the deadlines, with a sync-loss fault") {
    auto fake = bench();
    ManualClock clock(5s);
    GpioConfig config;
    config.pulses.push_back(PulseConfig{"sync", {"gpiochip0", "SYNC"}, 1.0, 100ms, false, {"sync_loss"}});
    auto io = *GpioIo::open(fake, clock, config);
    Recorder rec;
    io->start(rec);
    const auto& sync = fake.line("gpiochip0", 4);
    std::vector<Timestamp> edges;
    for (int i = 0; i < 4; ++i) {  // the engine's loop: sleep to the deadline (here: set the clock), tick
        clock.set(*io->next_deadline());
        edges.push_back(clock.now());
        io->on_time(rec);
    }
    CHECK(edges == std::vector<Timestamp>{5100ms, 6s, 6100ms, 7s});
    CHECK(sync.written == std::vector<int>{0, 1, 0, 1, 0, 1});  // request at 0, then start at 5 s rises
    clock.set(7050ms);
    io->set_fault_active("sync_loss", true, rec);
    CHECK(sync.physical == 0);
    CHECK_FALSE(io->next_deadline());
    clock.set(9500ms);
    io->set_fault_active("sync_loss", false, rec);
    CHECK(*io->next_deadline() == 10s);
    clock.set(10s);
    io->on_time(rec);
    CHECK(sync.physical == 1);
    CHECK(io->pulse_counters("sync")->missed == 0);
    CHECK(io->pulse_counters("sync")->pulses == 4);
}

TEST_CASE("gpio io: open errors name the configured line") {
    auto fake = bench();
    ManualClock clock;
    GpioConfig config;
    config.inputs.push_back(InputConfig{"wow", {"gpiochip0", "NOPE"}, Bias::as_is, false, 0ns, {}});
    auto io = GpioIo::open(fake, clock, config);
    REQUIRE_FALSE(io);
    CHECK(io.error().code == GpioErrc::line_not_found);
    CHECK(io.error().message.find("gpio input 'wow'") != std::string::npos);
    CHECK(io.error().message.find("NOPE") != std::string::npos);

    config.inputs[0].line.line = "WOW";
    fake.hold_by_other("gpiochip0", 0, "gpio-keys");
    CHECK(GpioIo::open(fake, clock, config).error().code == GpioErrc::line_busy);

    FakeGpioBackend empty;
    CHECK(GpioIo::open(empty, clock, config).error().code == GpioErrc::no_chips);

    GpioConfig bad_pulse;
    bad_pulse.pulses.push_back(PulseConfig{"sync", {"gpiochip0", "SYNC"}, 10.0, 200ms, false, {}});
    auto refused = GpioIo::open(fake, clock, bad_pulse);
    REQUIRE_FALSE(refused);
    CHECK(refused.error().code == GpioErrc::invalid_argument);
}
