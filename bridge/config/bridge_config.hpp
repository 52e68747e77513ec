#pragma once
// The bench configuration (`hilgate run CONFIG`): buses, parameters with their bindings in both directions,
// validation and correction per parameter, and - through model_config - the truth source, the sensor models
// and the fault campaign. Parsed once at start-up into plain structs; every error is `file:line: message`.
#include <cstdint>
#include <optional>
#include <string>
#include <toml++/toml.h>
#include <vector>

#include "bridge/config/fusion_config.hpp"
#include "bridge/config/stimulus_config.hpp"
#include "bridge/validate/validator.hpp"

namespace hilgate::config {

enum class BusKind : std::uint8_t { a429, can, modbus_server, modbus_client, gpio };
std::string_view to_string(BusKind k);

// Where a bus's bytes or frames come from. A serial port, or a virtual bus (pty) hilgate creates, or for CAN
// a SocketCAN interface / the in-process loopback.
struct BusConfig {
    std::string name;
    BusKind kind = BusKind::a429;
    std::string port;  // a real device or an existing pty, opened as a serial port
    std::string pty;   // a virtual bus hilgate creates; the slave side is published as this symlink
    int baud = 115200;
    std::string frame = "8N1";
    std::string flow = "none";
    std::string framing = "cobs";
    std::string label_order = "wire";
    std::string byte_order = "little";
    std::string labels_file;  // empty: the built-in label database
    // A real port (USB converters get unplugged) is reopened with backoff from 100 ms doubling up to this.
    int reopen_max_ms = 5000;
    // true: hilgate itself plays the sensors on this bus (an emulated converter fed by the models' realisations)
    bool emulate = false;
    // true: hilgate also reads back what it republishes on this virtual bus, as the system under test would
    bool readback = false;
    toml::table extra;  // kind-specific keys (CAN interface, Modbus address ...), read by that bus's adapter
    std::string file;
    int line = 0;
};

// A binding: which field of which frame on which bus is this parameter. `spec` keeps the kind-specific keys
// (label / equipment / sdi for ARINC-429; id / type for CAN; table / address / type / order for Modbus).
struct Binding {
    std::string bus;
    toml::table spec;
    std::string file;
    int line = 0;
};

enum class OnFailed : std::uint8_t { substitute, hold, pass };
// How the republished stream is marked while FAILED; `normal` substitutes transparently.
enum class FailedStatus : std::uint8_t { ncd, failure_warning, test, normal };

struct ParameterConfig {
    std::string name;
    std::string model;  // "<sensor>.<output>": the reference (and, on emulated buses, the realisation)
    bool circular = false;  // an angle in degrees that wraps at 360 (heading, track)
    std::string unit;       // the model output's SI unit ("m", "deg", "1"; "" unknown): bus units convert to it
    std::optional<Binding> source;
    std::vector<Binding> publish;
    validate::ValidationSettings validation;
    validate::CorrectionSettings correction;
    OnFailed on_failed = OnFailed::substitute;
    FailedStatus failed_status = FailedStatus::ncd;
    // While a [[stimulus]] feeding it is not at its set-point: false pauses validation (the samples are
    // recorded flagged and do not count against the sensor), true validates them as usual.
    bool validate_while_unsettled = false;
    std::string file;
    int line = 0;
    int model_line = 0;  // where `model` is written, for errors about it
};

struct BenchConfig {
    std::string name = "bench";
    double speed = 1.0;        // simulation time / wall time; 1 with real sensors
    double duration_s = 0;     // 0: until Ctrl-C
    double model_rate_hz = 100;
    std::uint64_t seed = 1;    // run seed: mixed into every sensor's seed; same seed, same run
    double status_rate_hz = 4;
    double latency_allowance_ms = 50;  // wall-clock transport latency tolerated on top of a stream's max interval
    std::string run_dir = "runs";  // where the record and report go
    std::string control_socket;    // empty: none
    // Thread placement (a CPU list each, "2" or "2-3"; empty: any CPU). frame_path_cpus: the event loop
    // (frames in, decisions, frames out); worker_cpus: every other thread (recorder, MQTT, Modbus workers).
    std::vector<int> frame_path_cpus, worker_cpus;
    int frame_path_priority = 0;  // SCHED_FIFO priority of the event loop, 1..99 (CAP_SYS_NICE); 0: normal
};

// [mqtt]: publish corrected values and health to a broker, take commands from it. Topics are
// <topic_prefix>/<bench name>/...; many benches share one broker by their bench names.
struct MqttConfig {
    std::string host = "localhost";
    int port = 1883;  // 8883 is the usual TLS port
    std::string username;
    std::string password;  // or password_env = "VARIABLE": read from the environment at start-up
    std::string client_id;  // empty: hilgate-<bench>
    std::string tls_ca_file;  // any tls_* key turns TLS on; ca file or dir verifies the broker
    std::string tls_ca_dir;
    std::string tls_cert_file, tls_key_file;  // client certificate
    bool tls_insecure = false;                // skip the broker host name check (test brokers only)
    std::string topic_prefix = "hilgate";
    std::string bench;         // [bench] name
    double rate_hz = 10;       // per parameter at most; a health change is always sent
    double heartbeat_s = 1;    // <prefix>/<bench>/status
    int keepalive_s = 10;      // the broker declares us offline (last will) after 1.5 x this without traffic
    bool commands = true;      // subscribe <prefix>/<bench>/cmd/#
    bool tls() const { return !tls_ca_file.empty() || !tls_ca_dir.empty() || !tls_cert_file.empty(); }
    std::string file;
    int line = 0;
};

// [record]: what the run does when the record cannot be written (the disk is full).
enum class OnWriteFailure : std::uint8_t { go_on, stop };
struct RecordConfig {
    // go_on ("continue"): the run goes on, what is not written is counted; stop: the run stops cleanly.
    OnWriteFailure on_write_failure = OnWriteFailure::go_on;
};
std::string_view to_string(OnWriteFailure f);  // "continue" | "stop"
// [web] (or --web [ADDR:]PORT): the live web console (bridge/web). Loopback by default; a bench-network
// address needs a token the operator chose (token_file or token_env), else start-up refuses it.
struct WebConfig {
    std::string address = "127.0.0.1";
    int port = 8080;
    std::string token_file;  // the run's token, first line of this file
    std::string token_env;   // or from this environment variable; neither: a random token per run
    double stream_hz = 20;   // /api/stream frames per second, 10..20
    double history_s = 600;  // what a late joiner gets first
    std::string file;
    int line = 0;
};

struct BridgeConfig {
    std::string path;  // the main file
    BenchConfig bench;
    RecordConfig record;
    std::optional<MqttConfig> mqtt;  // present when the configuration has an [mqtt] section
    std::optional<WebConfig> web;    // present with a [web] section (or `--web`)
    std::vector<BusConfig> buses;
    std::vector<ParameterConfig> parameters;
    std::vector<FusionConfig> fusions;  // fused substitutes for FAILED parameters
    std::vector<StimulusConfig> stimuli;  // bench equipment commanded from the truth
    toml::table document;  // the whole merged document, for the model sections and the record
};

BridgeConfig parse_bridge_config(toml::table document, std::string path);
BridgeConfig load_bridge_config(const std::string& path);  // with includes

const BusConfig* find_bus(const BridgeConfig& c, std::string_view name);

}  // namespace hilgate::config
