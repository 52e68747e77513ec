#include <doctest/doctest.h>

#include <cmath>
#include <limits>

#include "bridge/engine/a429_port.hpp"
#include "bridge/engine/reference_history.hpp"
#include "bridge/engine/model_setup.hpp"
#include "bridge/engine/summary.hpp"

using namespace hilgate;
using namespace hilgate::engine;

TEST_CASE("reference history interpolates at the capture time, across the 0/360 wrap for angles") {
    ReferenceHistory h;
    h.push(0.00, {10.0, 1.0, true});
    h.push(0.01, {20.0, 3.0, true});
    CHECK(h.at(0.005, false).expected == doctest::Approx(15.0));
    CHECK(h.at(0.005, false).sigma == doctest::Approx(2.0));
    CHECK(h.at(0.02, false).expected == 20.0);  // newer than the newest: the newest
    CHECK(h.at(-1.0, false).expected == 10.0);  // older than the oldest: the oldest
    ReferenceHistory a;
    a.push(0.0, {359.0, 0.1, true});
    a.push(1.0, {1.0, 0.1, true});
    CHECK(a.at(0.5, true).expected == doctest::Approx(360.0));  // not 180
    ReferenceHistory many;
    for (int i = 0; i < 200; ++i) many.push(i * 0.01, {static_cast<double>(i), 0, true});
    CHECK(many.at(1.905, false).expected == doctest::Approx(190.5));
}

TEST_CASE("channel: healthy values pass corrected; FAILED substitutes the reference and flags it") {
    config::ParameterConfig p;
    p.name = "x";
    p.on_failed = config::OnFailed::substitute;
    p.failed_status = config::FailedStatus::ncd;
    p.correction.remove_bias = false;
    Channel c(p, 0, 0, 0);
    std::vector<HealthEvent> events;
    Measurement m;
    m.value = 100.5;
    const ReferenceValue ref{100.0, 1.0, true};
    Decision d = c.on_measurement(m, ref, events, 0);
    CHECK(d.value == 100.5);
    CHECK(d.status == PublishStatus::normal);
    m.status_valid = false;
    m.failure_declared = true;  // the sensor says it failed
    m.t_s = 1;
    d = c.on_measurement(m, ref, events, 0);
    CHECK(d.substituted);
    CHECK(d.value == 100.0);
    CHECK(d.status == PublishStatus::ncd);
    REQUIRE(events.size() == 1);
    CHECK(events[0].transition.to == validate::Health::failed);
}

TEST_CASE("channel: circular residuals wrap at 360 degrees") {
    config::ParameterConfig p;
    p.circular = true;
    Channel c(p, 0, 0, 0);
    std::vector<HealthEvent> events;
    Measurement m;
    m.value = 359.9;
    c.on_measurement(m, {0.1, 1.0, true}, events, 0);
    CHECK(c.validator().residual() == doctest::Approx(-0.2));
    CHECK(events.empty());
}

TEST_CASE("SSM codes for the republished status follow the label's table") {
    a429::LabelDef bnr;
    bnr.encoding = a429::Encoding::bnr;
    bnr.ssm = a429::default_ssm_table(a429::Encoding::bnr);
    CHECK(ssm_code(bnr, PublishStatus::normal, 1) == 3);
    CHECK(ssm_code(bnr, PublishStatus::ncd, 1) == 1);
    CHECK(ssm_code(bnr, PublishStatus::failure_warning, 1) == 0);
    a429::LabelDef bcd = bnr;
    bcd.encoding = a429::Encoding::bcd;
    bcd.ssm = a429::default_ssm_table(a429::Encoding::bcd);
    CHECK(ssm_code(bcd, PublishStatus::normal, -5) == 3);  // minus
    CHECK(ssm_code(bcd, PublishStatus::normal, 5) == 0);   // plus
}

TEST_CASE("summary: detection times, misses and false alarms") {
    using validate::Health;
    const std::vector<FaultWindow> windows{{"drift baro", "baro.altitude_m", "drift", 100, 200},
                                           {"bias dop", "dop.gs", "bias", 300, 350}};
    const std::vector<std::string> models{"baro.altitude_m", "dop.gs", "adc.cas"};
    const std::vector<std::string> names{"baro", "doppler", "cas"};
    std::vector<HealthEvent> events{
        {0, {112.5, Health::ok, Health::suspect, validate::kResidual}},
        {0, {113.0, Health::suspect, Health::failed, validate::kResidual}},
        {0, {204.0, Health::failed, Health::ok, 0}},
        {2, {50.0, Health::ok, Health::suspect, validate::kResidual}},
        {2, {50.2, Health::suspect, Health::ok, 0}},
        {2, {250.0, Health::ok, Health::failed, validate::kStale}},
    };
    Summary s = summarise(windows, events, models, names, 400, 10);
    REQUIRE(s.faults.size() == 2);
    CHECK(*s.faults[0].detected_s == 113.0);
    CHECK(*s.faults[0].recovered_s == 204.0);
    CHECK_FALSE(s.faults[1].detected_s);  // the Doppler bias was never detected
    REQUIRE(s.false_alarms.size() == 1);
    CHECK(s.false_alarms[0].parameter == "cas");
    CHECK(s.suspect_events == 1);
    CHECK_FALSE(s.passed());
    events.push_back({1, {300.4, Health::ok, Health::failed, validate::kResidual}});
    events.erase(events.begin() + 5);
    s = summarise(windows, events, models, names, 400, 10);
    CHECK(s.passed());
    CHECK(s.text().find("VERDICT: PASS") != std::string::npos);
    // A fault on an output no parameter validates cannot pass as detected.
    s = summarise({{"x", "nobody.out", "bias", 1, 2}}, {}, models, names, 400, 10);
    CHECK_FALSE(s.passed());
}

TEST_CASE("summary: a run stopped early is INCOMPLETE, not PASS: faults not reached or still open are listed") {
    using validate::Health;
    const std::vector<FaultWindow> windows{{"drift baro", "baro.altitude_m", "drift", 100, 200},
                                           {"bias dop", "dop.gs", "bias", 300, 350}};
    const std::vector<std::string> models{"baro.altitude_m", "dop.gs"};
    const std::vector<std::string> names{"baro", "doppler"};
    // Stopped at 150 s: the drift is running and not yet detected, the bias never started.
    Summary s = summarise(windows, {}, models, names, 150, 10);
    CHECK(s.verdict() == "FAIL");  // judged as if the run had ended there: the drift was missed
    s.stopped_early();
    CHECK(s.passed());
    CHECK_FALSE(s.complete());
    CHECK(s.verdict() == "INCOMPLETE");
    CHECK(s.text().find("OPEN      drift baro") != std::string::npos);
    CHECK(s.text().find("NOT RUN   bias dop") != std::string::npos);
    CHECK(s.text().find("VERDICT: INCOMPLETE") != std::string::npos);
    // Detected before the stop: judged; the one not reached still makes it incomplete.
    s = summarise(windows, {{0, {120, Health::suspect, Health::failed, validate::kResidual}}}, models, names, 150, 10);
    s.stopped_early();
    CHECK(s.faults[0].detected_s);
    CHECK_FALSE(s.faults[0].open);
    CHECK(s.verdict() == "INCOMPLETE");
    // Run to its end: PASS only when every fault was reached and detected.
    s = summarise(windows,
                  {{0, {120, Health::suspect, Health::failed, validate::kResidual}},
                   {1, {301, Health::suspect, Health::failed, validate::kResidual}}},
                  models, names, 400, 10);
    CHECK(s.verdict() == "PASS");
}

TEST_CASE("campaign: a named event (a GPIO trigger) starts the faults waiting for it, relative to its time") {
    const auto config = config::parse_bridge_config(toml::parse(R"(
        [[sensor]]
        name = "baro"
        type = "baro_altimeter"
        [[fault]]
        target = "baro.altitude_m"
        type = "bias"
        value = 50
        event = "touchdown"
        start_s = 2
        end_s = 12
    )"),
                                                    "events.toml");
    auto setup = build_models(config);
    Campaign& c = *setup.campaign;
    CHECK(c.windows().empty());  // not triggered yet: no window
    CHECK(*c.apply("baro.altitude_m", 5.0, 100.0) == 100.0);
    const auto before = c.revision();
    c.notify_event("liftoff", 6.0);  // another event: nothing
    CHECK(c.windows().empty());
    c.notify_event("touchdown", 10.0);
    CHECK(c.revision() != before);
    const auto w = c.windows();
    REQUIRE(w.size() == 1);
    CHECK(w[0].start_s == doctest::Approx(12.0));
    CHECK(w[0].end_s == doctest::Approx(22.0));
    CHECK(*c.apply("baro.altitude_m", 11.0, 100.0) == 100.0);
    CHECK(*c.apply("baro.altitude_m", 13.0, 100.0) == doctest::Approx(150.0));
}

TEST_CASE("channel: a silent stream is held flagged NCD until FAILED, never republished as fresh data") {
    config::ParameterConfig p;
    p.on_failed = config::OnFailed::pass;
    p.correction.remove_bias = false;
    p.validation.confirm_s = 1.0;
    Channel c(p, 0.05, 0.1, 0.0);  // stale after stale_factor x 100 ms
    std::vector<HealthEvent> events;
    const ReferenceValue ref{7.0, 1.0, true};
    // Never heard: nothing goes out before the stream is declared FAILED, then only flagged.
    bool failed_seen = false;
    for (double t = 0.01; t < 0.6; t += 0.01) {
        const auto d = c.on_tick(t, ref, events, 0);
        failed_seen |= c.validator().health() == validate::Health::failed;
        if (!failed_seen) CHECK_FALSE(d);
        if (d) CHECK(d->status == PublishStatus::ncd);
    }
    CHECK(failed_seen);
    Measurement m;
    m.t_s = 1.0;
    m.value = 7.5;
    c.on_measurement(m, ref, events, 0);
    // Quiet again: the last value is held at the nominal interval, flagged.
    int held = 0;
    for (double t = 1.01; t < 1.8; t += 0.01) {
        if (const auto d = c.on_tick(t, ref, events, 0)) {
            ++held;
            CHECK(d->value == 7.5);
            CHECK(d->status == PublishStatus::ncd);
            CHECK_FALSE(d->substituted);
        }
    }
    CHECK(held > 0);
}
