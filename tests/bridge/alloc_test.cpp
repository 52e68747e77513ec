// No heap allocation on the steady-state frame path: global operator new/delete are replaced by counting
// versions (in this binary only; they count nothing unless the calling thread is marked), an Engine runs on
// its own marked thread over two ptys, and after a warm-up every ARINC-429 word in -> republished word out,
// with the model ticks in between, must leave the count unchanged; likewise a DBC-bound CAN frame in ->
// its signals encoded into a DBC message out, on the in-process loopback. On failure the first call stacks
// are printed (resolve them with `addr2line -f -C -i -e test_bridge OFFSET`).
#include <doctest/doctest.h>
#include <execinfo.h>
#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <array>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <new>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "bridge/config/bridge_config.hpp"
#include "bridge/engine/engine.hpp"
#include "bridge/web/engine_link.hpp"
#include "drivers/arinc429/codec.hpp"
#include "drivers/arinc429/framer_cobs.hpp"
#include "drivers/arinc429/label_db.hpp"
#include "drivers/can/loopback.hpp"
#include "tests/bridge/record_fixture.hpp"

namespace {

thread_local bool t_counted = false;  // this thread's allocations are counted
thread_local bool t_in_hook = false;
std::atomic<std::uint64_t> g_allocations{0}, g_frees{0};
std::atomic<bool> g_tracing{false};
constexpr int kTraces = 6, kDepth = 24;
void* g_trace[kTraces][kDepth];
int g_trace_depth[kTraces];
std::atomic<int> g_traced{0};

void on_allocation() {
    if (!t_counted || t_in_hook) return;
    g_allocations.fetch_add(1, std::memory_order_relaxed);
    if (!g_tracing.load(std::memory_order_relaxed)) return;
    const int i = g_traced.fetch_add(1);
    if (i >= kTraces) return;
    t_in_hook = true;
    g_trace_depth[i] = backtrace(g_trace[i], kDepth);
    t_in_hook = false;
}

void on_free(void* p) {
    if (p && t_counted && !t_in_hook) g_frees.fetch_add(1, std::memory_order_relaxed);
}

void* allocate(std::size_t n) {
    on_allocation();
    if (void* p = std::malloc(n ? n : 1)) return p;
    throw std::bad_alloc();
}

void* allocate_aligned(std::size_t n, std::align_val_t a) {
    on_allocation();
    void* p = nullptr;
    if (posix_memalign(&p, std::max(sizeof(void*), static_cast<std::size_t>(a)), n ? n : 1) == 0) return p;
    throw std::bad_alloc();
}

// backtrace() loads libgcc on first use (with malloc): do it before anything is counted.
[[maybe_unused]] const int g_backtrace_ready = [] {
    void* frames[2];
    return backtrace(frames, 2);
}();

}  // namespace

void* operator new(std::size_t n) {
    return allocate(n);
}
void* operator new[](std::size_t n) {
    return allocate(n);
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
    try {
        return allocate(n);
    } catch (...) {
        return nullptr;
    }
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept {
    return operator new(n, t);
}
void* operator new(std::size_t n, std::align_val_t a) {
    return allocate_aligned(n, a);
}
void* operator new[](std::size_t n, std::align_val_t a) {
    return allocate_aligned(n, a);
}
void operator delete(void* p) noexcept {
    on_free(p), std::free(p);
}
void operator delete[](void* p) noexcept {
    on_free(p), std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
    on_free(p), std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
    on_free(p), std::free(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
    on_free(p), std::free(p);
}
void operator delete[](void* p, std::align_val_t) noexcept {
    on_free(p), std::free(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
    on_free(p), std::free(p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
    on_free(p), std::free(p);
}

using namespace hilgate;

namespace {

struct Pty {
    int master = -1, slave = -1;
    std::string path;
    Pty() {
        char name[64];
        REQUIRE(openpty(&master, &slave, name, nullptr, nullptr) == 0);
        termios t{};
        tcgetattr(slave, &t);
        cfmakeraw(&t);
        tcsetattr(slave, TCSANOW, &t);
        path = name;
    }
    ~Pty() { close(master), close(slave); }
};

// A man-in-the-middle bench: two air-data words read on `in`, validated against their models (a gate so wide
// they stay OK: the healthy steady state), republished on `out`; one fault scheduled for later.
config::BridgeConfig bench_config(const Pty& in, const Pty& out) {
    std::string text = "[bench]\nname = \"alloc\"\nspeed = 1\nduration_s = 600\nmodel_rate_hz = 100\n";
    for (const auto& [name, path] : {std::pair{"in", in.path}, {"out", out.path}})
        text += "[[bus]]\nname = \"" + std::string(name) + "\"\nkind = \"a429\"\nport = \"" + path +
                "\"\nframing = \"cobs\"\n";
    text += R"([[sensor]]
name = "adc"
type = "air_data"
[[sensor]]
name = "baro"
type = "baro_altimeter"
[[fault]]
target = "baro.altitude_m"
type = "bias"
value = 10.0
start_s = 500
end_s = 510
)";
    for (const auto& [name, model, label] :
         {std::tuple{"pressure_altitude", "adc.pressure_altitude_m", "203"},
          {"baro_altitude", "baro.altitude_m", "204"}})
        text += "[[parameter]]\nname = \"" + std::string(name) + "\"\nmodel = \"" + model +
                "\"\ngate_sigma = 1e12\nsource = { bus = \"in\", label = \"" + label +
                "\", equipment = \"adc\" }\npublish = { bus = \"out\", label = \"" + label +
                "\", equipment = \"adc\" }\n";
    return config::parse_bridge_config(toml::parse(text, std::string_view("alloc.toml")), "alloc.toml");
}

struct NullObserver final : engine::RunObserver {
    std::uint64_t samples = 0;
    void on_sample(const engine::SampleRecord&) override { ++samples; }
    void on_health(const engine::HealthEvent&) override {}
    void on_fault(std::string_view, std::string_view, bool, double) override {}
};

// One word in (values vary: a frozen word would be a health event), waits for its republished frame.
bool ping(const Pty& in, const Pty& out, unsigned i) {
    static const a429::LabelDb& db = a429::LabelDb::builtin();
    const a429::LabelDef* def = db.find(i % 2 ? 0204 : 0203, "adc");
    const a429::CobsTimestampFramer framer;
    std::array<std::byte, 16> frame{};
    const auto word = a429::encode(*def, 10000.0 + (i % 500), 0);
    const std::size_t n = framer.encode({*word, 0, std::nullopt}, frame);
    if (::write(in.master, frame.data(), n) != static_cast<ssize_t>(n)) return false;
    std::array<std::byte, a429::CobsTimestampFramer::kFrameBytes> got{};
    std::size_t have = 0;
    while (have < got.size()) {
        pollfd p{out.master, POLLIN, 0};
        if (poll(&p, 1, 5000) != 1) return false;
        const ssize_t r = ::read(out.master, got.data() + have, got.size() - have);
        if (r <= 0) return false;
        have += static_cast<std::size_t>(r);
    }
    return got.back() == std::byte{0};
}

struct Counted {
    std::uint64_t allocations = 0, frees = 0, frames = 0;
};

// Runs the engine on its own counted thread; ping(i) sends frame i and waits for what it republishes.
// A stream client of the web console: reads /api/stream until stopped, or (`reads` false) connects, asks and
// never reads again, so the server's writes to it back up.
struct StreamClient {
    int fd = -1;
    std::atomic<bool> stop{false};
    std::atomic<std::uint64_t> bytes{0};
    std::thread reader;
    StreamClient(int port, bool reads) {
        fd = ::socket(AF_INET, SOCK_STREAM, 0);
        sockaddr_in a{};
        a.sin_family = AF_INET;
        a.sin_port = htons(static_cast<std::uint16_t>(port));
        a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        REQUIRE(::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0);
        const std::string request = "GET /api/stream HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) + "\r\n\r\n";
        REQUIRE(::write(fd, request.data(), request.size()) == static_cast<ssize_t>(request.size()));
        if (!reads) {
            int tiny = 1;  // the smallest receive buffer: the server's writes to it block soon
            setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &tiny, sizeof tiny);
            return;
        }
        reader = std::thread([this] {
            char buffer[4096];
            while (!stop) {
                pollfd p{fd, POLLIN, 0};
                if (poll(&p, 1, 100) != 1) continue;
                const ssize_t n = ::read(fd, buffer, sizeof buffer);
                if (n <= 0) break;
                bytes += static_cast<std::uint64_t>(n);
            }
        });
    }
    ~StreamClient() {
        stop = true;
        if (reader.joinable()) reader.join();
        ::close(fd);
    }
};

template <class Ping>
Counted count_steady_state(const config::BridgeConfig& config, bool with_observer, Ping ping,
                           bool with_console = false) {
    engine::RunOptions options;
    options.live_status = false;
    engine::Engine e(config, options);
    NullObserver observer;
    if (with_observer) e.add_observer(&observer);
    // The console's feed on the frame path, its threads serving five stream clients (one that never reads).
    std::unique_ptr<web::WebConsole> console;
    std::vector<std::unique_ptr<StreamClient>> clients;
    if (with_console) {
        config::WebConfig web;
        web.port = 0;
        console = web::start_console(e, config, web, false);
        for (int i = 0; i < 5; ++i) clients.push_back(std::make_unique<StreamClient>(console->port(), i != 4));
    }
    std::thread loop([&] {
        t_counted = true;
        e.run();
    });
    // The warm-up also spans model ticks (every 10 ms): on a loaded machine 500 words can go by before one.
    constexpr unsigned kWarmup = 500, kFrames = 4000;
    constexpr auto kWarmupTime = std::chrono::milliseconds(300);
    Counted c;
    bool ok = true;
    const auto warmup_end = std::chrono::steady_clock::now() + kWarmupTime;
    unsigned warmup = 0;
    for (; ok && (warmup < kWarmup || std::chrono::steady_clock::now() < warmup_end); ++warmup) ok = ping(warmup);
    const std::uint64_t a0 = g_allocations.load(), f0 = g_frees.load();
    g_traced = 0;
    g_tracing = true;
    for (unsigned i = warmup; ok && i < warmup + kFrames; ++i, ++c.frames) ok = ping(i);
    c.allocations = g_allocations.load() - a0;
    c.frees = g_frees.load() - f0;
    g_tracing = false;
    pthread_kill(loop.native_handle(), SIGTERM);  // blocked there, read by the loop's signalfd: a clean stop
    loop.join();
    CHECK(ok);
    if (console) {
        const auto cc = console->counters();
        MESSAGE("web console: " << cc.frames << " frames, " << cc.clients_total << " clients, " << cc.skipped
                                << " frames skipped for slow clients, " << cc.dropped << " samples dropped");
        CHECK(cc.clients_total == 5);
        CHECK(cc.frames > 0);
        for (int i = 0; i < 4; ++i) CHECK(clients[static_cast<std::size_t>(i)]->bytes > 0);
        clients.clear();
        console.reset();
    }
    if (with_observer) CHECK(observer.samples >= warmup + kFrames);
    return c;
}

Counted count_a429_steady_state(bool with_observer, bool with_console = false) {
    Pty in, out;
    return count_steady_state(
        bench_config(in, out), with_observer, [&](unsigned i) { return ping(in, out, i); }, with_console);
}

// AIR_DATA in (intel BaroAlt 0.5 ft - 1000, motorola Cas 0.1 kt), both signals republished in AIR_DATA_OUT.
constexpr const char* kAirDataDbc = R"(VERSION ""

BU_: ADC SUT

BO_ 291 AIR_DATA: 8 ADC
 SG_ BaroAlt : 0|16@1+ (0.5,-1000) [-1000|31767.5] "ft" SUT
 SG_ Cas : 39|12@0+ (0.1,0) [0|409.5] "kt" SUT

BO_ 292 AIR_DATA_OUT: 8 SUT
 SG_ BaroAlt : 0|16@1+ (0.5,-1000) [-1000|31767.5] "ft" ADC
 SG_ Cas : 39|12@0+ (0.1,0) [0|409.5] "kt" ADC
)";

// Two DBC buses on the loopback (interfaces no kernel has, so the fallback is taken where SocketCAN exists).
config::BridgeConfig can_dbc_config(const std::string& dbc_path) {
    std::string text = "[bench]\nname = \"alloc-can\"\nspeed = 1\nduration_s = 600\nmodel_rate_hz = 100\n";
    for (const auto* name : {"in", "out"})
        text += "[[bus]]\nname = \"" + std::string(name) + "\"\nkind = \"can\"\ninterface = \"hg-alloc-dbc-" +
                name + "\"\nfallback = \"loopback\"\ndbc = \"" + dbc_path + "\"\n";
    text +=
        "[[sensor]]\nname = \"adc\"\ntype = \"air_data\"\n[[sensor]]\nname = \"baro\"\ntype = "
        "\"baro_altimeter\"\n";
    // remove_bias = false: the decisions are the measurements, so ping_dbc can compare the bytes
    for (const auto& [name, model, signal] : {std::tuple{"baro_altitude", "baro.altitude_m", "BaroAlt"},
                                              {"computed_airspeed", "adc.cas_mps", "Cas"}})
        text += "[[parameter]]\nname = \"" + std::string(name) + "\"\nmodel = \"" + model +
                "\"\ngate_sigma = 1e12\nremove_bias = false\n"
                "source = { bus = \"in\", message = \"AIR_DATA\", signal = \"" +
                signal + "\" }\n" + "publish = { bus = \"out\", message = \"AIR_DATA_OUT\", signal = \"" +
                signal + "\" }\n";
    return config::parse_bridge_config(toml::parse(text, std::string_view("alloc-can.toml")),
                                       "alloc-can.toml");
}

// One AIR_DATA frame in (both signals vary), waits for the two AIR_DATA_OUT frames its decisions make: the
// second carries both signals, so its payload is the frame that came in (every value passes, uncorrected).
bool ping_dbc(can::CanBus& adc, can::CanBus& sut, unsigned i) {
    can::CanFrame f;
    f.id = 291;
    f.len = 8;
    const unsigned alt = 12000 + i % 500, cas = 2500 + i % 300;  // 5000 ft and 250 kt, stepping by one count
    f.data[0] = static_cast<std::uint8_t>(alt), f.data[1] = static_cast<std::uint8_t>(alt >> 8);
    f.data[4] = static_cast<std::uint8_t>(cas >> 4), f.data[5] = static_cast<std::uint8_t>((cas & 0xF) << 4);
    if (!adc.send(f)) return false;
    for (int got = 0; got < 2;) {
        pollfd p{sut.fd(), POLLIN, 0};
        if (poll(&p, 1, 5000) != 1) return false;
        for (can::CanFrame out; got < 2;) {
            auto r = sut.receive(out);
            if (!r) return false;
            if (!*r) break;
            if (out.id != 292 || out.len != 8) return false;
            if (++got == 2 && out.data != f.data) return false;
        }
    }
    return true;
}

void print_traces() {
    const int n = std::min(g_traced.load(), kTraces);
    for (int i = 0; i < n; ++i) {
        MESSAGE("allocation " << i + 1 << " on the frame path, call stack (innermost first):");
        backtrace_symbols_fd(g_trace[i], g_trace_depth[i], STDERR_FILENO);
    }
}

}  // namespace

TEST_CASE("engine frame path: no heap allocation per word in steady state, no observer") {
    const Counted c = count_a429_steady_state(false);
    INFO(c.frames << " words in and out; " << c.allocations << " allocations, " << c.frees << " frees");
    if (c.allocations) print_traces();
    CHECK(c.frames == 4000);
    CHECK(c.allocations == 0);
    CHECK(c.frees == 0);
}

TEST_CASE(
    "engine frame path: no heap allocation per word in steady state, with an observer (as the recorder)") {
    const Counted c = count_a429_steady_state(true);
    INFO(c.frames << " words in and out; " << c.allocations << " allocations, " << c.frees << " frees");
    if (c.allocations) print_traces();
    CHECK(c.frames == 4000);
    CHECK(c.allocations == 0);
    CHECK(c.frees == 0);
}

TEST_CASE("engine frame path: no heap allocation per word with the web console open and 5 stream clients") {
    const Counted c = count_a429_steady_state(true, true);
    INFO(c.frames << " words in and out; " << c.allocations << " allocations, " << c.frees << " frees");
    if (c.allocations) print_traces();
    CHECK(c.frames == 4000);
    CHECK(c.allocations == 0);
    CHECK(c.frees == 0);
}

TEST_CASE("engine frame path: no heap allocation per DBC-bound CAN frame in and DBC message out") {
    const record::test::TempDir dir;
    const std::string dbc = dir.write("air_data.dbc", kAirDataDbc);
    auto adc = can::LoopbackBus::open("hilgate:hg-alloc-dbc-in");
    auto sut = can::LoopbackBus::open("hilgate:hg-alloc-dbc-out");
    REQUIRE(adc);
    REQUIRE(sut);
    const Counted c =
        count_steady_state(can_dbc_config(dbc), true, [&](unsigned i) { return ping_dbc(**adc, **sut, i); });
    INFO(c.frames << " frames in, twice as many out; " << c.allocations << " allocations, " << c.frees
                  << " frees");
    if (c.allocations) print_traces();
    CHECK(c.frames == 4000);
    CHECK(c.allocations == 0);
    CHECK(c.frees == 0);
}
