// Replay of CAN and Modbus sources gives a sample the Measurement the live port gave it: the bus resolution
// (one count of an integer type in SI: quantum^2/12 added to the variance), NODATA as an invalid status, the
// stream's intervals. Checked against the live ports fed hand-made frames and registers, and against a
// recorded engine run (sigma, health and published value, sample for sample).
#include <doctest/doctest.h>

#include <cmath>
#include <string>
#include <vector>

#include "bridge/engine/can_port.hpp"
#include "bridge/engine/engine.hpp"
#include "bridge/engine/modbus_client_port.hpp"
#include "bridge/engine/summary.hpp"
#include "bridge/record/sqlite_db.hpp"
#include "bridge/record/sqlite_recorder.hpp"
#include "bridge/replay/recording.hpp"
#include "bridge/replay/replayer.hpp"
#include "drivers/can/loopback.hpp"
#include "tests/bridge/port_fixture.hpp"
#include "tests/bridge/record_fixture.hpp"

using namespace hilgate;
using namespace hilgate::engine::test;

namespace {

constexpr double kFt = 0.3048;  // m, exactly

// Baro altitude as a CANaerospace LONG in feet (standard id 320 is in metres) and test-set altitude as a
// Modbus i32 of half feet; `can_type` / `modbus_type` FLOAT / f32 make the twin without quantisation.
config::BridgeConfig bench(const std::string& can_interface, int modbus_port,
                           const std::string& can_type = "LONG", const std::string& modbus_type = "i32",
                           const std::string& extra = "") {
    const std::string text = R"([bench]
name = "quantum-test"
speed = 20
duration_s = 30

[[bus]]
name = "ins-can"
kind = "can"
interface = ")" + can_interface +
                             R"("
fallback = "loopback"
emulate = true

[[bus]]
name = "test-set"
kind = "modbus-client"
host = "127.0.0.1"
port = )" + std::to_string(modbus_port) +
                             R"(
period_ms = 20
emulate = true

[[sensor]]
name = "baro"
type = "baro_altimeter"
seed = 12

[[sensor]]
name = "adc"
type = "air_data"
seed = 11

[[parameter]]
name = "baro_altitude"
model = "baro.altitude_m"
source = { bus = "ins-can", name = "baro_corrected_altitude", type = ")" +
                             can_type + R"(", unit = "ft" }

[[parameter]]
name = "test_set_altitude"
model = "adc.pressure_altitude_m"
source = { bus = "test-set", address = 0, type = ")" +
                             modbus_type + R"(", scale = 0.5, unit = "ft" }
)" + extra;
    return config::parse_bridge_config(toml::parse(text, std::string_view("quantum-test.toml")),
                                       "quantum-test.toml");
}

// A CANaerospace frame by hand: id, node, data type, service 0, message code, big-endian data.

struct Row {
    double sigma, published;
    int health, reasons;
    bool no_data = false;  // NODATA: NaN measured, no resolution term
};

// Equal bit for bit, or both NaN. (A value polled before a model tick and handed over after it used to
// differ in its last bit, 4 runs in 14 under load, until the record kept the tick it was decided at.)
bool same(double a, double b) {
    return a == b || (std::isnan(a) && std::isnan(b));
}

struct Collect final : engine::RunObserver {
    void on_sample(const engine::SampleRecord& s) override {
        rows.push_back({s.sigma, s.decision.value, static_cast<int>(s.health), static_cast<int>(s.reasons)});
        parameters.push_back(s.parameter);
    }
    void on_health(const engine::HealthEvent&) override {}
    void on_fault(std::string_view, std::string_view, bool, double) override {}
    std::vector<Row> rows;
    std::vector<std::size_t> parameters;
};

std::vector<Row> replay_rows(const config::BridgeConfig& config, const std::string& path,
                             std::vector<std::size_t>* params) {
    record::Database db(path, record::Database::Mode::read_only);
    const auto info = replay::read_info(db);
    replay::Replayer r(config, info.windows);
    Collect c;
    r.add_observer(&c);
    replay::for_each_sample(db, [&](const replay::RecordedSample& s) { r.feed(s); });
    if (params) *params = c.parameters;
    return c.rows;
}

}  // namespace

TEST_CASE("replay: a CAN LONG and a Modbus i32 sample carry the resolution the live ports give them") {
    const auto config = bench("hgq-can-ports", free_tcp_port());
    const replay::RecordedStreams streams(config);

    // The live CAN port, fed 1000 ft as a LONG (00 00 03 E8) and a NODATA frame by another node.
    engine::CanPort can(config.buses[0], 0, true);
    can.bind_input(0, config.parameters[0], *config.parameters[0].source);
    can.start();
    REQUIRE(can.on_loopback());
    auto peer = can::LoopbackBus::open("hilgate:hgq-can-ports");
    REQUIRE(peer);
    engine::EventLoop loop;
    RecordingHost host;
    can.attach(loop, host);
    REQUIRE((*peer)->send(canas_frame(320, 9, 3, 0, {0x00, 0x00, 0x03, 0xE8})));
    REQUIRE((*peer)->send(canas_frame(320, 9, 0, 1, {})));
    run_until(loop, [&] { return host.measurements.size() >= 2; });
    REQUIRE(host.measurements.size() == 2);
    const auto& live = host.measurements[0];
    CHECK(live.value == doctest::Approx(1000 * kFt));
    CHECK(live.quantum == doctest::Approx(kFt));  // one count of a LONG in feet
    const auto replayed = streams.measurement({0, live.t_s, live.value, live.raw, 0, 0});
    CHECK(replayed.quantum == live.quantum);
    CHECK(replayed.status_valid == live.status_valid);
    // NODATA: NaN with an invalid status, live and replayed (the record holds NaN as NULL, read back as NaN).
    const auto& nodata = host.measurements[1];
    REQUIRE(std::isnan(nodata.value));
    CHECK_FALSE(nodata.status_valid);
    const auto replayed_nodata = streams.measurement({0, nodata.t_s, nodata.value, nodata.raw, 0, 0});
    CHECK_FALSE(replayed_nodata.status_valid);
    CHECK(replayed_nodata.failure_declared == nodata.failure_declared);
    CHECK(replayed_nodata.quantum == nodata.quantum);

    // The live Modbus client polling its emulated device: 1000 ft in half-foot counts.
    engine::ModbusClientPort modbus(config.buses[1], 1, true);
    modbus.bind_input(1, config.parameters[1], *config.parameters[1].source);
    modbus.start();
    engine::EventLoop modbus_loop;
    RecordingHost modbus_host;
    modbus.attach(modbus_loop, modbus_host);
    modbus.emulate(1, 0.0, 1000 * kFt, {});
    run_until(modbus_loop, [&] { return !modbus_host.measurements.empty(); });
    REQUIRE_FALSE(modbus_host.measurements.empty());
    const auto& polled = modbus_host.measurements[0];
    CHECK(polled.value == doctest::Approx(1000 * kFt));
    CHECK(polled.quantum == doctest::Approx(0.5 * kFt));
    CHECK(streams.measurement({1, polled.t_s, polled.value, polled.raw, 0, 0}).quantum == polled.quantum);

    // Floating-point types carry no resolution term, live or replayed.
    const auto floats = bench("hgq-can-ports-f", free_tcp_port(), "FLOAT", "f32");
    const replay::RecordedStreams float_streams(floats);
    CHECK(float_streams.encoding(0).quantum_si == 0.0);
    CHECK(float_streams.encoding(1).quantum_si == 0.0);
    // The stream's intervals are the live port's: three 20 ms polls, in simulation time at speed 20.
    CHECK(streams.encoding(1).max_interval_s == doctest::Approx(3 * 0.020 * 20));
}

TEST_CASE(
    "replay: a recorded CAN and Modbus run re-validates with the live sigma, health and published value") {
    record::test::TempDir dir;
    // NODATA on the CAN altitude for 4 s (SSM 1 maps to CANaerospace NODATA on an emulated CAN bus).
    const std::string nodata = R"(
[[fault]]
target = "baro.altitude_m"
type = "ssm"
ssm = 1
start_s = 10
end_s = 14
)";
    const int port = free_tcp_port();
    const auto config = bench("hgq-can-run", port, "LONG", "i32", nodata);
    const std::string path = dir.path + "/run.db";
    record::test::record_engine_run(config, path);
    std::vector<Row> live;
    std::vector<std::size_t> live_parameters;
    {
        record::Database db(path, record::Database::Mode::read_only);
        auto q = db.prepare(
            "SELECT parameter, sigma, published, health, reasons, measured IS NULL FROM samples ORDER BY "
            "rowid");
        while (q.step()) {
            live_parameters.push_back(static_cast<std::size_t>(q.integer(0)));
            live.push_back({q.real(1), q.is_null(2) ? std::nan("") : q.real(2),
                            static_cast<int>(q.integer(3)), static_cast<int>(q.integer(4)),
                            q.integer(5) != 0});
        }
    }
    std::vector<std::size_t> parameters;
    const auto replayed = replay_rows(config, path, &parameters);
    REQUIRE(replayed.size() == live.size());
    std::size_t can = 0, modbus = 0, no_data = 0, unequal = 0;
    for (std::size_t i = 0; i < live.size(); ++i) {
        REQUIRE(parameters[i] == live_parameters[i]);
        (parameters[i] == 0 ? can : modbus) += 1;
        no_data += live[i].no_data;
        if (live[i].sigma != replayed[i].sigma || !same(live[i].published, replayed[i].published) ||
            live[i].health != replayed[i].health || live[i].reasons != replayed[i].reasons)
            ++unequal;
    }
    CHECK(can > 100);
    CHECK(modbus > 20);
    CHECK(no_data > 10);  // the NODATA window was recorded
    CHECK(unequal == 0);

    // The sigma's resolution term is quantum^2 / 12 of the bus: 1 ft for the LONG, 0.5 ft for the i32. The
    // FLOAT / f32 twin of the bench replays the same references without it.
    const auto twin = replay_rows(bench("hgq-can-twin", port, "FLOAT", "f32", nodata), path, nullptr);
    REQUIRE(twin.size() == replayed.size());
    for (std::size_t i = 0; i < replayed.size(); i += 7) {
        const double q = parameters[i] == 0 ? kFt : 0.5 * kFt;
        if (live[i].no_data || !std::isfinite(twin[i].sigma)) continue;
        CHECK(replayed[i].sigma * replayed[i].sigma - twin[i].sigma * twin[i].sigma ==
              doctest::Approx(q * q / 12).epsilon(1e-6));
    }
}
