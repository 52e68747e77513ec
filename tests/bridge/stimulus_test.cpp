// Stimulus devices: profiles as data, reply parsing, the session's write-then-verify against the emulated
// instrument, the settle rule, and the truth the bench applies.
#include <doctest/doctest.h>

#include <cmath>
#include <deque>
#include <set>
#include <sstream>

#include "bridge/config/config_keys.hpp"
#include "bridge/config/config_error.hpp"
#include "bridge/config/stimulus_config.hpp"
#include "bridge/engine/channel.hpp"
#include "bridge/engine/engine.hpp"
#include "bridge/stimulus/instrument.hpp"
#include "bridge/stimulus/instrument_server.hpp"
#include "bridge/stimulus/profile.hpp"
#include "bridge/stimulus/session.hpp"
#include "bridge/stimulus/settle.hpp"
#include "models/truth/atmosphere.hpp"
#include "models/truth/bench_truth.hpp"

using namespace hilgate;
using namespace hilgate::stimulus;

namespace {

// A LineLink straight into an Instrument, on a clock the test moves.
class InstrumentLink final : public LineLink {
  public:
    explicit InstrumentLink(Instrument& i) : instrument_(&i) {}
    Result<void> send(std::string_view line) override {
        sent.emplace_back(line);
        if (auto r = instrument_->handle(line, t_s)) replies_.push_back(*r);
        return {};
    }
    Result<std::string> receive(std::chrono::milliseconds) override {
        if (replies_.empty()) return tl::unexpected(Error{ErrorKind::no_answer, "no reply"});
        std::string r = replies_.front();
        replies_.pop_front();
        return r;
    }
    double t_s = 0;
    std::vector<std::string> sent;

  private:
    Instrument* instrument_;
    std::deque<std::string> replies_;
};

std::string error_of(auto&& f) {
    try {
        f();
    } catch (const config::ConfigError& e) {
        return e.what();
    }
    return "";
}

constexpr std::string_view kMinimal = R"(name = "t"
control = "GO"
safe = ["STOP"]
[[quantity]]
name = "x"
truth = "pressure_altitude_m"
unit = "ft"
set = "X {value}"
measure = "X?"
)";

}  // namespace

TEST_CASE("every shipped profile loads, and a profile error names its line") {
    const auto names = shipped_profiles();
    CHECK(names.size() == 6);
    for (auto n : names) {
        const Profile p = load_profile(std::string(n));
        CHECK(p.name == n);
        CHECK(!p.safe.empty());
        CHECK(!p.quantities.empty());
    }
    const Profile adts = load_profile("druck-adts405");
    REQUIRE(adts.find("altitude"));
    CHECK(adts.find("altitude")->settled_mask == 2);
    CHECK(adts.find("cas")->to_si.to_si(1.0) == doctest::Approx(1852.0 / 3600.0));

    CHECK(parse_profile(kMinimal, "p.toml").quantities.size() == 1);
    std::string bad(kMinimal);
    bad.replace(bad.find("X {value}"), 9, "X 5");
    CHECK(error_of([&] { parse_profile(bad, "p.toml"); }).find("p.toml:8:") == 0);
    bad = kMinimal;
    bad.replace(bad.find("\"ft\""), 4, "\"furlong\"");
    CHECK(error_of([&] { parse_profile(bad, "p.toml"); }).find("unknown unit 'furlong'") != std::string::npos);
    bad = kMinimal;
    bad.replace(bad.find("safe = [\"STOP\"]"), 15, "");
    CHECK(error_of([&] { parse_profile(bad, "p.toml"); }).find("safe-state sequence") != std::string::npos);
    CHECK(error_of([] { load_profile("no-such-set"); }).find("shipped: acutrol-rate-table") != std::string::npos);
}

TEST_CASE("replies: plain numbers, echoed headers, in-limits flags, garbage and error codes") {
    CHECK(parse_reply("1234.5", false)->value == 1234.5);
    CHECK(parse_reply("MEAS:PRES ALT,1234.50\r", true)->value == 1234.5);
    const auto inl = parse_reply(":SENS:PRES:INL 1013.25, 1", true);
    REQUIRE(inl);
    CHECK(inl->value == 1013.25);
    CHECK(inl->flag == 1.0);
    CHECK(parse_reply(":R:P 1,12.5", true, ":R:P 1")->value == 12.5);  // the axis is part of the echo
    CHECK(parse_reply("meas:pres alt,99", true, "MEAS:PRES? ALT")->value == 99);
    CHECK_FALSE(parse_reply("#@!garbage", false));
    CHECK_FALSE(parse_reply("12.5 ft", false));
    CHECK_FALSE(parse_reply("", false));
    CHECK(parse_error_code("0,\"No error\"") == 0);
    CHECK(parse_error_code("-113,\"Undefined header\"") == -113);
    CHECK_FALSE(parse_error_code("garbage"));
    CHECK(fill("SOUR:PRES ALT,{value}", 1234.5) == "SOUR:PRES ALT,1234.5");
    CHECK(fill("ST={value}", -0.00001) == "ST=0");
    CHECK(fill("RT={rate}", 100.0) == "RT=100");
}

TEST_CASE("a session brings the test set up, commands, verifies and reads back; refusals and silence are errors") {
    Instrument adts(load_profile("druck-adts405"), InstrumentSettings{});
    InstrumentLink link(adts);
    Session session(adts.profile(), link);
    const auto id = session.start({6000.0, 300.0});
    REQUIRE(id);
    CHECK(id->find("druck-adts405") != std::string::npos);
    CHECK(adts.controlling());
    CHECK(std::find(link.sent.begin(), link.sent.end(), "SOUR:RATE ALT,6000") != link.sent.end());

    REQUIRE(session.command(0, 1500.0));
    CHECK(adts.target(0) == 1500.0);
    link.t_s = 30;  // 6000 ft/min: 1500 ft in 15 s, then settled
    const auto m = session.measure(0);
    REQUIRE(m);
    CHECK(m->value == doctest::Approx(1500.0).epsilon(0.001));
    link.t_s = 31;
    const auto bits = session.status();
    REQUIRE(bits);
    CHECK((*bits & 2u) == 2u);

    const auto refused = session.command(0, 70000.0);  // beyond the profile's limits
    REQUIRE_FALSE(refused);
    CHECK(refused.error().kind == ErrorKind::device_error);
    CHECK(refused.error().message.find("-222") != std::string::npos);
    CHECK(adts.target(0) == 1500.0);

    REQUIRE(session.safe());
    CHECK(adts.target(0) == 0.0);

    InstrumentSettings mute;
    mute.no_response = true;
    mute.fault_at_s = 0;
    Instrument silent(load_profile("druck-adts405"), mute);
    InstrumentLink quiet(silent);
    Session s2(silent.profile(), quiet);
    const auto nothing = s2.start({});
    REQUIRE_FALSE(nothing);
    CHECK(nothing.error().kind == ErrorKind::no_answer);
}

TEST_CASE("the echoed-header profile (PACE) reads value and in-limits flag") {
    Instrument pace(load_profile("druck-pace"), InstrumentSettings{});
    InstrumentLink link(pace);
    Session session(pace.profile(), link);
    REQUIRE(session.start({10.0}));
    REQUIRE(session.command(0, 900.0));
    link.t_s = 60;
    REQUIRE(session.measure(0));
    link.t_s = 61;
    const auto m = session.measure(0);
    REQUIRE(m);
    CHECK(m->value == doctest::Approx(900.0).epsilon(1e-4));
    CHECK(m->in_limits == true);
}

TEST_CASE("settle: tolerance held for the dwell, a maximum wait that makes a stimulus fault once per episode") {
    SettleTracker t({10.0, 1.0, 5.0});
    CHECK(t.update(0.0, 1000, 900, std::nullopt) == SettleState::moving);
    CHECK(t.update(1.0, 1000, 995, std::nullopt) == SettleState::moving);
    CHECK(t.update(1.5, 1000, 998, std::nullopt) == SettleState::moving);
    CHECK(t.update(2.0, 1000, 1001, std::nullopt) == SettleState::settled);
    CHECK(t.update(3.0, 2000, 1001, std::nullopt) == SettleState::moving);
    CHECK(t.update(8.5, 2000, 1500, std::nullopt) == SettleState::timed_out);
    CHECK(t.update(9.0, 2000, 1600, std::nullopt) == SettleState::timed_out);
    CHECK(t.timeouts() == 1);
    CHECK(t.update(9.5, 2000, 2000, true) == SettleState::timed_out);  // in, not yet for the dwell
    CHECK(t.update(10.5, 2000, 1000, true) == SettleState::settled);  // the device's flag wins over tolerance
}

TEST_CASE("bench truth keeps air data consistent: pressure altitude, static pressure, Mach and TAS from CAS") {
    models::TruthState s;
    s.pressure_altitude_m = 0;
    s.static_temperature_k = models::isa::kT0_k + 5;  // ISA + 5 K
    const models::BenchValue values[] = {{models::BenchQuantity::pressure_altitude_m, 3000.0},
                                         {models::BenchQuantity::cas_mps, 120.0},
                                         {models::BenchQuantity::heading_deg, 370.0}};
    models::apply_bench_truth(s, values);
    CHECK(s.static_pressure_pa == doctest::Approx(models::isa::pressure_pa(3000.0)));
    CHECK(s.static_temperature_k == doctest::Approx(models::isa::temperature_k(3000.0) + 5));
    CHECK(models::isa::cas_from_tas_mps(s.tas_mps, s.static_pressure_pa, s.static_temperature_k) ==
          doctest::Approx(120.0));
    CHECK(s.heading_rad == doctest::Approx(10.0 * M_PI / 180.0));
    CHECK(s.sin_heading == doctest::Approx(std::sin(10.0 * M_PI / 180.0)));
    models::BenchQuantity q{};
    CHECK(models::parse_bench_quantity("static_pressure_pa", q));
    CHECK_FALSE(models::parse_bench_quantity("latitude_deg", q));
}

namespace hilgate::cli {
std::optional<std::string> help_topic(std::string_view name, std::span<const std::string_view> args);
}

TEST_CASE("hilgate help stimulus documents every key the parsers accept") {
    const auto text = cli::help_topic("stimulus", {});
    REQUIRE(text);
    // The keys a reference line documents: its first column, "name" or "a, b, c", before two spaces.
    std::set<std::string> documented;
    std::istringstream lines(*text);
    for (std::string line; std::getline(lines, line);) {
        const auto start = line.find_first_not_of(' ');
        if (start == std::string::npos || start == 0) continue;
        std::string column = line.substr(start, line.find("  ", start) - start);
        for (std::size_t at = 0; at != std::string::npos;) {
            const auto comma = column.find(", ", at);
            documented.insert(column.substr(at, comma == std::string::npos ? comma : comma - at));
            at = comma == std::string::npos ? comma : comma + 2;
        }
    }
    const auto has = [&](std::string_view k) { return documented.count(std::string(k)) == 1; };
    for (auto k : config::key_names(config::config_table("stimulus"))) CHECK_MESSAGE(has(k), k);
    for (auto k : config::key_names(config::config_table("stimulus.quantity"))) CHECK_MESSAGE(has(k), k);
    for (auto k : kProfileKeys) CHECK_MESSAGE(has(k), k);
    for (auto k : kProfileQuantityKeys) CHECK_MESSAGE(has(k), k);
    CHECK_FALSE(cli::help_topic("no-such-topic", {}));
}

namespace {
// Throws on the first stimulus readback: an error after start-up, from inside the run.
struct FailingObserver final : engine::RunObserver {
    void on_sample(const engine::SampleRecord&) override {}
    void on_health(const engine::HealthEvent&) override {}
    void on_fault(std::string_view, std::string_view, bool, double) override {}
    void on_stimulus(const engine::StimulusRecord& r) override {
        if (r.kind == engine::StimulusRecord::Kind::readback) throw std::runtime_error("disk on fire");
    }
};
}  // namespace

TEST_CASE("an error after start-up still sends the safe state before the engine is gone") {
    const BackgroundInstrument adts("druck-adts405");
    const std::string text = "[bench]\nduration_s = 30\n[[stimulus]]\nname = \"adts\"\nprofile = \"druck-adts405\"\n"
                             "tcp = \"127.0.0.1:" + std::to_string(adts.port()) +
                             "\"\nrate_hz = 20\n[stimulus.quantity.altitude]\n";
    const auto config = config::parse_bridge_config(toml::parse(text), "t.toml");
    FailingObserver failing;
    bool thrown = false;
    {
        engine::RunOptions options;
        options.live_status = false;
        engine::Engine e(config, options);
        e.add_observer(&failing);
        try {
            e.run();
        } catch (const std::runtime_error& err) {
            thrown = std::string(err.what()) == "disk on fire";
        }
    }  // the engine is destroyed here, as `hilgate run` unwinds
    CHECK(thrown);
    const auto lines = adts.lines();
    REQUIRE_FALSE(lines.empty());
    CHECK(std::any_of(lines.begin(), lines.end(), [](const auto& l) { return l.starts_with("SOUR:PRES ALT,"); }));
    CHECK(lines.back() == "SOUR:GTGR?");
    CHECK(std::find(lines.begin(), lines.end(), "SOUR:GTGR") != lines.end());
}

TEST_CASE("the two-letter test set (CR) and the rate table (echoed prefix) run through the same session") {
    for (const char* name : {"laversab-6300", "acutrol-rate-table", "acutrol-rate-table-rate"}) {
        CAPTURE(name);
        Instrument device(load_profile(name), InstrumentSettings{});
        InstrumentLink link(device);
        Session session(device.profile(), link);
        REQUIRE(session.start({0.0, 0.0}));
        CHECK(device.controlling());
        REQUIRE(session.command(0, 120.0));
        CHECK(device.target(0) == 120.0);
        link.t_s = 600;
        const auto m = session.measure(0);
        REQUIRE(m);
        CHECK(m->value == doctest::Approx(120.0).epsilon(0.01));
        REQUIRE(session.safe());
        CHECK(device.target(0) == 0.0);
    }
    const Profile laversab = load_profile("laversab-6300");
    CHECK(laversab.terminator == Terminator::cr);
    CHECK(laversab.find("altitude")->set == "ST={value}");
}

TEST_CASE("a sample taken while its stimulus is unsettled is not judged: the health stands, reason stimulus") {
    config::ParameterConfig p;
    p.name = "pressure_altitude";
    engine::Channel c(p, 0.0, 0.1, 0.0);
    std::vector<engine::HealthEvent> events;
    engine::ReferenceValue ref{1000.0, 5.0, true};
    const auto sample = [](double t, double v) {
        engine::Measurement m;
        m.t_s = t;
        m.value = v;
        return m;
    };
    c.on_measurement(sample(0.0, 1001.0), ref, events, 0);
    ref.paused = true;
    for (int i = 1; i <= 20; ++i) c.on_measurement(sample(0.05 * i, 1500.0), ref, events, 0);  // 100 sigma off
    CHECK(c.validator().health() == validate::Health::ok);
    CHECK(c.validator().counters().paused == 20);
    CHECK(c.validator().counters().samples == 1);
    CHECK((c.validator().reasons() & validate::kStimulus) != 0);
    CHECK(events.empty());
    CHECK_FALSE(c.on_tick(1.05, ref, events, 0));  // heard from: not stale
    ref.paused = false;
    c.on_measurement(sample(1.1, 1500.0), ref, events, 0);
    CHECK(c.validator().health() == validate::Health::suspect);  // judged again
    CHECK((c.validator().reasons() & validate::kStimulus) == 0);
}

TEST_CASE("a rate table in rate mode follows a body rate; its readback gates but cannot be the bench truth") {
    const std::string head = "[[stimulus]]\nname = \"table\"\nprofile = \"acutrol-rate-table-rate\"\n"
                             "tcp = \"127.0.0.1:9888\"\n[stimulus.quantity.rate]\n";
    const auto config = config::parse_bridge_config(toml::parse(head), "t.toml");
    REQUIRE(config.stimuli.size() == 1);
    CHECK(config.stimuli[0].quantities[0].setpoint == "yaw_rate_degps");
    CHECK_FALSE(config.stimuli[0].quantities[0].readback_is_truth);
    const auto error = error_of([&] {
        config::parse_bridge_config(toml::parse(head + "truth = true\n", std::string_view("t.toml")), "t.toml");
    });
    CHECK(error.find("t.toml:6:") == 0);
    CHECK(error.find("truth.yaw_rate_degps cannot be taken from a readback") != std::string::npos);
}
