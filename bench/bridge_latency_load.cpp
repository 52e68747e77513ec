#include "bench/bridge_latency_load.hpp"

#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace hilgate::bench {

namespace {

struct CanModel {
    const char* model;
    const char* unit;  // the model output's SI unit, as the binding carries it
};
constexpr CanModel kCanModels[] = {{"adc.pressure_altitude_m", "m"}, {"adc.cas_mps", "m/s"},
                                   {"ins.pitch_deg", "deg"},         {"ins.roll_deg", "deg"},
                                   {"ins.heading_deg", "deg"},       {"adc.tas_mps", "m/s"}};
constexpr int kFirstCanId = 100;

struct ModbusRegister {
    const char* name;
    int address;
    const char* unit;
    const char* model;
};
// The default map of `hilgate emulate modbus` (an air-data test set): HR 0-5, three f32 ABCD.
constexpr ModbusRegister kModbusRegisters[] = {{"altitude", 0, "ft", "adc.pressure_altitude_m"},
                                               {"airspeed", 2, "kt", "adc.cas_mps"},
                                               {"vertical_speed", 4, "ft/min", "ins.velocity_north_mps"}};

std::string read_file(const std::string& path) {
    std::ifstream f(path);
    return {std::istreambuf_iterator<char>(f), {}};
}

std::uint64_t at(const BusCounters& c, const std::string& bus, const std::string& key) {
    const auto b = c.find(bus);
    if (b == c.end()) return 0;
    const auto k = b->second.find(key);
    return k == b->second.end() ? 0 : k->second;
}

std::uint64_t delta(const BusCounters& a, const BusCounters& b, const std::string& bus,
                    const std::string& key) {
    const std::uint64_t x = at(a, bus, key), y = at(b, bus, key);
    return y >= x ? y - x : 0;
}

std::string can_sensor_bus(int k) {
    return "can" + std::to_string(k);
}
std::string can_sut_bus(int k) {
    return "can" + std::to_string(k) + "-sut";
}
std::string modbus_bus(int d) {
    return "mb" + std::to_string(d);
}

}  // namespace

int LoadPlan::can_parameters_per_bus() const {
    if (can_buses == 0 || can_rate <= 0) return 0;
    return static_cast<int>(std::ceil(can_rate / model_rate_hz - 1e-9));
}

std::string load_config(const LoadPlan& plan) {
    std::ostringstream c;
    const int n = plan.can_parameters_per_bus();
    if (n > 2047 - kFirstCanId)
        throw std::runtime_error("too many CAN parameters per bus: raise --model-rate");
    // One frame per tick at most (Engine::emulate_sensors): a period below the tick sends on every tick.
    const double dt_s = 1.0 / plan.model_rate_hz;
    const double period_s = n > 0 ? std::max(n / plan.can_rate, 0.95 * dt_s) : dt_s;
    for (int k = 0; k < plan.can_buses; ++k)
        c << "[[bus]]\nname = \"" << can_sensor_bus(k) << "\"\nkind = \"can\"\ninterface = \"vcan" << 2 * k
          << "\"\nfallback = \"loopback\"\nemulate = true\n\n[[bus]]\nname = \"" << can_sut_bus(k)
          << "\"\nkind = \"can\"\ninterface = \"vcan" << 2 * k + 1
          << "\"\nfallback = \"loopback\"\nreadback = true\n\n";
    for (int k = 0; k < plan.can_buses; ++k)
        for (int j = 0; j < n; ++j) {
            const CanModel& m = kCanModels[j % std::size(kCanModels)];
            c << "[[parameter]]\nname = \"" << can_sensor_bus(k) << "_" << j << "\"\nmodel = \"" << m.model
              << "\"\non_failed = \"pass\"\nremove_bias = false\n"
              << "source = { bus = \"" << can_sensor_bus(k) << "\", id = " << kFirstCanId + j
              << ", type = \"FLOAT\", unit = \"" << m.unit << "\", max_interval_ms = " << 2e3 * period_s
              << " }\n"
              << "publish = { bus = \"" << can_sut_bus(k) << "\", id = " << kFirstCanId + j
              << ", type = \"FLOAT\", unit = \"" << m.unit << "\" }\n\n";
        }
    // Stimulus devices load the bridge with their workers and readbacks; their readbacks are not the truth
    // here (the measured channels' references stay the profile's).
    for (int d = 0; d < plan.stimulus_devices; ++d)
        c << "[[stimulus]]\nname = \"stim" << d << "\"\nprofile = \"druck-adts405\"\ntcp = \"127.0.0.1:"
          << plan.stimulus_ports.at(static_cast<std::size_t>(d)) << "\"\nrate_hz = " << plan.stimulus_hz
          << "\n[stimulus" << ".quantity.altitude]\ntruth = false\n[stimulus.quantity.cas]\ntruth = false\n\n";
    if (plan.modbus_devices == 0) return c.str();
    if (plan.modbus_ports.size() != static_cast<std::size_t>(plan.modbus_devices) + 1)
        throw std::runtime_error("the Modbus peers' ports are not known");
    const auto period_ms = std::max(1L, std::lround(1000.0 / plan.modbus_hz));
    for (int d = 0; d < plan.modbus_devices; ++d)
        c << "[[bus]]\nname = \"" << modbus_bus(d)
          << "\"\nkind = \"modbus-client\"\nhost = \"127.0.0.1\"\nport = " << plan.modbus_ports[d]
          << "\nperiod_ms = " << period_ms << "\n\n";
    c << "[[bus]]\nname = \"mb-sut\"\nkind = \"modbus-server\"\nbind = \"127.0.0.1\"\nport = "
      << plan.modbus_ports.back() << "\n\n";
    int sut_address = 0;
    for (int d = 0; d < plan.modbus_devices; ++d)
        for (const auto& r : kModbusRegisters) {
            c << "[[parameter]]\nname = \"" << modbus_bus(d) << "_" << r.name << "\"\nmodel = \"" << r.model
              << "\"\non_failed = \"pass\"\nremove_bias = false\nsource = { bus = \"" << modbus_bus(d)
              << "\", address = " << r.address << ", type = \"f32\", unit = \"" << r.unit
              << "\" }\npublish = { bus = \"mb-sut\", address = " << sut_address << ", type = \"f32\" }\n\n";
            sut_address += 2;
        }
    return c.str();
}

namespace {

int free_tcp_port() {
    const int fd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t len = sizeof a;
    if (fd < 0 || bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
        getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0)
        throw std::runtime_error("no free TCP port");
    close(fd);
    return ntohs(a.sin_port);
}

// The peer prints "hilgate: modbus tcp server on 127.0.0.1:PORT" once it listens (port 0: it picked one).
int wait_listening(pid_t pid, const std::string& err_path) {
    for (int i = 0; i < 200; ++i) {
        const std::string s = read_file(err_path);
        if (const auto p = s.find("server on 127.0.0.1:");
            p != std::string::npos && s.find('\n', p) != s.npos)
            return std::stoi(s.substr(p + 20));
        int status = 0;
        if (waitpid(pid, &status, WNOHANG) == pid) break;
        usleep(25'000);
    }
    throw std::runtime_error("the Modbus peer did not start: see " + err_path);
}

}  // namespace

Peers start_modbus_peers(const std::string& hilgate, LoadPlan& plan, const std::string& dir) {
    Peers peers{{}, dir};
    plan.modbus_ports.clear();
    for (int d = 0; d < plan.modbus_devices; ++d) {
        const std::string err = dir + "/" + modbus_bus(d) + ".err";
        const pid_t pid = fork();
        if (pid == 0) {
            const int fd = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
            dup2(fd, 1);
            dup2(fd, 2);
            const sched_param normal{0};  // a peer, not part of what is measured: never the harness's FIFO
            sched_setscheduler(0, SCHED_OTHER, &normal);
            const std::string rate = std::to_string(plan.modbus_hz);
            execl(hilgate.c_str(), hilgate.c_str(), "emulate", "modbus", "--tcp", "127.0.0.1:0", "--rate",
                  rate.c_str(), static_cast<char*>(nullptr));
            _exit(127);
        }
        peers.pids.push_back(pid);
        plan.modbus_ports.push_back(wait_listening(pid, err));
    }
    if (plan.modbus_devices > 0) plan.modbus_ports.push_back(free_tcp_port());
    plan.stimulus_ports.clear();
    for (int d = 0; d < plan.stimulus_devices; ++d) {
        const int port = free_tcp_port();
        const pid_t pid = fork();
        if (pid == 0) {
            const std::string err = dir + "/stim" + std::to_string(d) + ".err";
            const int fd = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
            dup2(fd, 1);
            dup2(fd, 2);
            const sched_param normal{0};
            sched_setscheduler(0, SCHED_OTHER, &normal);
            const std::string endpoint = "127.0.0.1:" + std::to_string(port);
            execl(hilgate.c_str(), hilgate.c_str(), "emulate", "testset", "--tcp", endpoint.c_str(), "--quiet",
                  static_cast<char*>(nullptr));
            _exit(127);
        }
        peers.pids.push_back(pid);
        plan.stimulus_ports.push_back(port);
    }
    return peers;
}

void stop_peers(Peers& peers) {
    for (const pid_t pid : peers.pids) kill(pid, SIGINT);
    for (const pid_t pid : peers.pids) waitpid(pid, nullptr, 0);
    peers.pids.clear();
}

std::optional<std::string> control_request(const std::string& socket_path, std::string_view request) {
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    if (socket_path.size() >= sizeof addr.sun_path) return std::nullopt;
    std::memcpy(addr.sun_path, socket_path.c_str(), socket_path.size() + 1);
    const int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0) return std::nullopt;
    std::string reply;
    if (connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0) {
        const std::string line = std::string(request) + "\n";
        if (write(fd, line.data(), line.size()) == static_cast<ssize_t>(line.size())) {
            char buf[65536];
            for (ssize_t n; (n = read(fd, buf, sizeof buf)) > 0;)
                reply.append(buf, static_cast<std::size_t>(n));
        }
    }
    close(fd);
    if (reply.empty()) return std::nullopt;
    return reply;
}

// The reply is one line of JSON whose "buses" array holds flat objects: {"frames_in":1,"kind":"can",…}.
BusCounters parse_status_json(std::string_view json) {
    BusCounters out;
    auto p = json.find("\"buses\":[");
    if (p == json.npos) return out;
    p += 9;
    while ((p = json.find('{', p)) != json.npos) {
        const auto end = json.find('}', p);
        if (end == json.npos) break;
        std::string name;
        std::map<std::string, std::uint64_t> values;
        for (auto q = json.find('"', p); q < end; q = json.find('"', q)) {
            const auto key_end = json.find('"', q + 1);
            const std::string key(json.substr(q + 1, key_end - q - 1));
            q = key_end + 2;  // past `":`
            if (json[q] == '"') {
                const auto value_end = json.find('"', q + 1);
                if (key == "name") name = json.substr(q + 1, value_end - q - 1);
                q = value_end + 1;
            } else {
                values[key] = std::strtoull(json.data() + q, nullptr, 10);
            }
            q = json.find_first_of(",}", q);
            if (q >= end) break;
        }
        if (!name.empty()) out[name] = std::move(values);
        p = end + 1;
    }
    return out;
}

// Rows "NAME KIND key value key value …" after the parameter table (a kind names the row as a bus).
BusCounters parse_status_table(std::string_view text) {
    BusCounters out;
    std::istringstream lines{std::string(text)};
    for (std::string line; std::getline(lines, line);) {
        std::istringstream words(line);
        std::string name, kind;
        if (!(words >> name >> kind)) continue;
        if (kind != "can" && kind != "a429" && kind != "modbus-client" && kind != "modbus-server") continue;
        auto& values = out[name];
        std::string key, value;
        while (words >> key >> value)
            if (!value.empty() && std::isdigit(static_cast<unsigned char>(value[0])))
                values[key] = std::stoull(value);
    }
    return out;
}

LoadResult summarise_load(const LoadPlan& plan, const BusCounters& start, const BusCounters& end,
                          double window_s, const BusCounters& totals) {
    LoadResult r;
    r.window_s = window_s;
    r.counters_seen = !start.empty() && !end.empty() && window_s > 0;
    const double per_s = r.counters_seen ? 1.0 / window_s : 0.0;  // rates stay 0 when a sample is missing
    for (int k = 0; k < plan.can_buses; ++k) {
        const auto in = can_sensor_bus(k), sut = can_sut_bus(k);
        r.can_in_per_s += static_cast<double>(delta(start, end, in, "frames_in")) * per_s / plan.can_buses;
        r.can_out_per_s += static_cast<double>(delta(start, end, sut, "frames_out")) * per_s / plan.can_buses;
        r.can_emulated += at(totals, in, "emulated_out");
        r.can_in += at(totals, in, "frames_in");
        r.can_out += at(totals, sut, "frames_out");
        r.can_readback += at(totals, sut, "readback_frames");
        for (const char* key : {"lost", "kernel_rx_dropped", "send_errors", "out_of_range", "decode_errors"})
            r.can_lost += at(totals, in, key) + at(totals, sut, key);
        const auto emulated = at(totals, in, "emulated_out"), received = at(totals, in, "frames_in");
        const auto out = at(totals, sut, "frames_out"), read = at(totals, sut, "readback_frames");
        r.can_in_flight += (emulated > received ? emulated - received : 0) + (out > read ? out - read : 0);
    }
    for (const auto& [bus, values] : totals) {  // in0.., out0..: the ARINC-429 converters
        const auto value = [&](const char* key) { return values.count(key) ? values.at(key) : 0; };
        if (bus.rfind("out", 0) == 0) r.a429_write_drops += value("write_drops");
        if (bus.rfind("in", 0) == 0) r.a429_input_errors += value("framing_errors") + value("overruns");
    }
    for (int d = 0; d < plan.modbus_devices; ++d) {
        const auto bus = modbus_bus(d);
        r.modbus_polls_per_s +=
            static_cast<double>(delta(start, end, bus, "polls")) * per_s / plan.modbus_devices;
        r.modbus_polls += at(totals, bus, "polls");
        r.modbus_values += at(totals, bus, "values_in");
        r.modbus_failed += at(totals, bus, "failed_polls") + at(totals, bus, "queue_dropped");
    }
    return r;
}

void parse_record_line(std::string_view out, LoadResult& r) {
    const auto p = out.find("Record: ");
    if (p == out.npos) return;
    const auto open = out.find(" (", p);
    if (open == out.npos) return;
    r.record_samples = std::strtoull(out.data() + open + 2, nullptr, 10);
    const auto comma = out.find(", ", open);
    if (comma != out.npos) r.record_dropped = std::strtoull(out.data() + comma + 2, nullptr, 10);
}

std::uint64_t load_lost(const LoadResult& r) {
    return r.can_lost + r.modbus_failed + r.record_dropped;
}

}  // namespace hilgate::bench
