// The shared fault set on hand-made streams.
#include <doctest/doctest.h>

#include <cmath>
#include <map>

#include "models/faults/bus_faults.hpp"
#include "models/faults/fault.hpp"

using namespace hilgate::models;

namespace {
FaultSpec spec(FaultType type, double value = 0.0, double start = 10.0, double end = 20.0) {
    FaultSpec s;
    s.type = type;
    s.value = value;
    s.has_value = true;
    s.schedule.start_s = start;
    s.schedule.end_s = end;
    return s;
}
}  // namespace

TEST_CASE("bias, scale, drift apply only inside the window; ramp-in is linear") {
    Rng rng(1);
    Fault bias(spec(FaultType::bias, 5.0));
    CHECK(*bias.apply(9.9, 100.0, rng) == 100.0);
    CHECK(*bias.apply(10.0, 100.0, rng) == 105.0);
    CHECK(*bias.apply(20.0, 100.0, rng) == 100.0);

    Fault scale(spec(FaultType::scale, 2.0));
    CHECK(*scale.apply(15.0, 3.0, rng) == 6.0);

    FaultSpec d = spec(FaultType::drift);
    d.rate_per_s = 0.5;
    Fault drift(d);
    CHECK(*drift.apply(14.0, 1.0, rng) == doctest::Approx(1.0 + 0.5 * 4.0));

    FaultSpec r = spec(FaultType::bias, 10.0);
    r.schedule.ramp_s = 4.0;
    Fault ramp(r);
    CHECK(*ramp.apply(11.0, 0.0, rng) == doctest::Approx(2.5));
    CHECK(*ramp.apply(15.0, 0.0, rng) == doctest::Approx(10.0));
}

TEST_CASE("repeat: the window recurs with its period") {
    Rng rng(1);
    FaultSpec s = spec(FaultType::bias, 1.0, 10.0, 12.0);
    s.schedule.repeat_s = 5.0;
    Fault f(s);
    CHECK(f.active(10.5));
    CHECK(!f.active(13.0));
    CHECK(f.active(15.5));
    CHECK(f.active(20.1));
    CHECK(!f.active(22.5));
}

TEST_CASE("stuck freezes the value at the window start (or a given value); dropout and intermittent drop") {
    Rng rng(1);
    FaultSpec s = spec(FaultType::stuck);
    s.has_value = false;
    Fault stuck(s);
    stuck.apply(9.0, 1.0, rng);
    CHECK(*stuck.apply(10.0, 2.0, rng) == 2.0);
    CHECK(*stuck.apply(11.0, 3.0, rng) == 2.0);
    CHECK(*stuck.apply(21.0, 4.0, rng) == 4.0);

    Fault at(spec(FaultType::stuck, -7.0));
    CHECK(*at.apply(12.0, 3.0, rng) == -7.0);

    Fault drop(spec(FaultType::dropout));
    CHECK(!drop.apply(12.0, 1.0, rng).has_value());
    CHECK(drop.apply(25.0, 1.0, rng).has_value());
    CHECK(drop.dropped() == 1);

    FaultSpec i = spec(FaultType::intermittent);
    i.on_s = 1.0;
    i.off_s = 2.0;
    Fault inter(i);
    CHECK(inter.apply(10.5, 1.0, rng).has_value());
    CHECK(!inter.apply(11.5, 1.0, rng).has_value());
    CHECK(!inter.apply(12.9, 1.0, rng).has_value());
    CHECK(inter.apply(13.2, 1.0, rng).has_value());
}

TEST_CASE("delay returns the value from delay_s ago") {
    Rng rng(1);
    FaultSpec s = spec(FaultType::delay, 0.0, 0.0, 1e9);
    s.delay_s = 0.5;
    Fault f(s, 128);
    for (int k = 0; k < 100; ++k) {
        const double t = k * 0.1;
        const auto v = f.apply(t, t * 10.0, rng);
        if (t < 0.5 - 1e-9)
            CHECK(!v.has_value());
        else
            CHECK(*v == doctest::Approx((t - 0.5) * 10.0).epsilon(1e-9));
    }
}

TEST_CASE("quantise, oscillation, noise, spikes by probability and by times") {
    Rng rng(1);
    CHECK(*Fault(spec(FaultType::quantise, 0.25)).apply(15.0, 1.13, rng) == doctest::Approx(1.25));
    FaultSpec o = spec(FaultType::oscillation, 2.0);
    o.frequency_hz = 0.25;
    Fault osc(o);
    CHECK(*osc.apply(11.0, 0.0, rng) == doctest::Approx(2.0));  // quarter period after the start

    Fault noise(spec(FaultType::noise, 3.0, 0.0, 1e9));
    double s2 = 0.0;
    for (int k = 0; k < 100000; ++k) s2 += std::pow(*noise.apply(k * 0.01, 0.0, rng), 2);
    CHECK(std::sqrt(s2 / 100000) == doctest::Approx(3.0).epsilon(0.02));

    FaultSpec p = spec(FaultType::spike, 50.0, 0.0, 1e9);
    p.probability = 0.1;
    Fault spikes(p);
    int n = 0;
    for (int k = 0; k < 100000; ++k) n += *spikes.apply(k * 0.01, 0.0, rng) != 0.0;
    CHECK(n / 1e5 == doctest::Approx(0.1).epsilon(0.03));

    FaultSpec t = spec(FaultType::spike, 9.0, 0.0, 1e9);
    t.times_s = {1.0, 2.0};
    Fault timed(t);
    int hits = 0;
    for (int k = 0; k < 300; ++k) hits += *timed.apply(k * 0.01, 0.0, rng) == 9.0;
    CHECK(hits == 2);
}

TEST_CASE("condition and event triggers start the schedule when they fire") {
    Rng rng(1);
    FaultSpec s = spec(FaultType::bias, 1.0, 2.0, 5.0);  // 2 s after the trigger, for 3 s
    s.trigger.kind = Trigger::Kind::condition;
    s.trigger.value_name = "truth.height_above_terrain_m";
    s.trigger.compare = Compare::less;
    s.trigger.threshold = 300.0;
    Fault f(s);
    std::map<std::string, double, std::less<>> values{{"truth.height_above_terrain_m", 500.0}};
    ValueLookup lookup = [&](std::string_view name) -> std::optional<double> {
        auto it = values.find(name);
        return it == values.end() ? std::nullopt : std::optional<double>(it->second);
    };
    f.evaluate_trigger(10.0, lookup);
    CHECK(!f.active(13.0));
    values["truth.height_above_terrain_m"] = 250.0;
    f.evaluate_trigger(20.0, lookup);
    CHECK(!f.active(21.0));
    CHECK(f.active(22.5));
    CHECK(!f.active(25.5));

    FaultSpec e = spec(FaultType::bias, 1.0, 0.0, 1.0);
    e.trigger.kind = Trigger::Kind::event;
    e.trigger.event = "gear_up";
    Fault ev(e);
    ev.notify_event("flaps", 3.0);
    CHECK(!ev.active(3.5));
    ev.notify_event("gear_up", 4.0);
    CHECK(ev.active(4.5));
}

TEST_CASE("bus faults carry their kind and share the activation") {
    BusFault f{"adc.label_203", SsmForcing{0}, Activation({5.0, 10.0, 0.0, 0.0}, {})};
    CHECK(bus_fault_name(f.kind) == "ssm");
    CHECK(f.activation.active(6.0));
    CHECK(!f.activation.active(11.0));
    CHECK(bus_fault_name(BusFaultKind{ModbusException{2}}) == "modbus_exception");
}
