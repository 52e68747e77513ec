#include "bridge/config/config_keys.hpp"

#include <fmt/format.h>
#include <algorithm>
#include <deque>
#include <stdexcept>

#include "models/sensors/sensor_model.hpp"

namespace hilgate::config {
namespace {

// clang-format off
constexpr KeyDoc kTopLevel[] = {
    {"include", "[strings]", "-", "", "other files merged in first (relative to this file); arrays of tables are appended"},
    {"bench", "table", "-", "", "the run: name, speed, duration, seed, thread placement"},
    {"truth", "table", "the demo flight", "", "where the true state comes from: a flight profile or a CSV flight"},
    {"sensor", "[[tables]]", "-", "", "a reference model (one per sensor)"},
    {"fault", "[[tables]]", "-", "", "a scheduled or triggered fault on a sensor output or a bus"},
    {"bus", "[[tables]]", "-", "", "an ARINC-429 converter, CAN interface, Modbus server or device, GPIO chip"},
    {"parameter", "[[tables]]", "-", "", "a value: its model, where it is read, where it is republished, its gates"},
    {"mqtt", "table", "-", "", "publish values and health to an MQTT broker, take commands from it"},
    {"web", "table", "-", "", "the live web console (also `--web [ADDR:]PORT`)"},
    {"fusion", "[[tables]]", "-", "", "a fused substitute for a FAILED parameter, from the other sensors"},
    {"stimulus", "[[tables]]", "-", "", "bench equipment commanded from the truth (the closed loop)"},
    {"record", "table", "-", "", "what the run does when the record cannot be written"},
};

constexpr KeyDoc kRecord[] = {
    {"on_write_failure", "string", "\"continue\"", "", "continue (the run goes on, the loss counted and said) or stop (the run ends cleanly); either way the run exits 1"},
};

constexpr KeyDoc kBench[] = {
    {"name", "string", "\"bench\"", "", "letters, digits, - and _; names the record file and the MQTT topics"},
    {"speed", "number", "1", "", "simulation seconds per wall second, (0, 1000]; 1 with real sensors"},
    {"duration_s", "number", "0", "s", "run time in simulation seconds; 0 runs until Ctrl-C or SIGTERM"},
    {"model_rate_hz", "number", "100", "Hz", "model tick rate, 1..10000"},
    {"status_rate_hz", "number", "4", "Hz", "refresh rate of the live status table"},
    {"seed", "integer", "1", "", "the run seed, mixed into every sensor's seed: same seed, same run"},
    {"latency_allowance_ms", "number", "50", "ms", "transport latency tolerated on top of a stream's max interval before it is stale"},
    {"run_dir", "string", "\"runs\"", "", "where the record (RUN.db) and the report go"},
    {"control_socket", "string", "-", "", "path of the control socket (`hilgate ctl`); none when absent"},
    {"frame_path_cpus", "CPU list", "-", "", "CPUs of the event loop, as taskset -c writes them (\"2\", \"2-3,5\")"},
    {"worker_cpus", "CPU list", "-", "", "CPUs of every other thread (recorder, MQTT, Modbus and stimulus workers)"},
    {"frame_path_priority", "integer", "0", "", "SCHED_FIFO priority of the event loop, 1..99 (root or CAP_SYS_NICE); 0: normal"},
};

constexpr KeyDoc kTruth[] = {
    {"source", "string", "\"profile\"", "", "\"profile\" (segments below, or the demo flight) or \"csv\""},
    {"file", "string", "required with csv", "", "the CSV flight (relative to the configuration file)"},
    {"segment", "[[tables]]", "the demo flight", "", "[[truth.segment]]: the flight, segment by segment"},
    {"start_lat_deg", "number", "50.4017", "deg", "start latitude (WGS-84)"},
    {"start_lon_deg", "number", "30.4497", "deg", "start longitude"},
    {"field_elevation_m", "number", "179", "m", "field elevation above the ellipsoid"},
    {"start_heading_deg", "number", "262", "deg", "true heading at the start"},
    {"start_utc_s", "number", "1782900000", "s", "UTC of the start, seconds since 1970 (2026-07-01 10:00)"},
    {"wind_from_deg", "number", "300", "deg", "wind direction (from)"},
    {"wind_speed_mps", "number", "8", "m/s", "wind speed at the field"},
    {"wind_shear_mps_per_km", "number", "2", "m/s per km", "extra wind speed per km above the field"},
    {"qnh_pa", "number", "101325", "Pa", "sea-level pressure"},
    {"isa_deviation_k", "number", "0", "K", "temperature deviation from ISA"},
    {"magnetic_variation_deg", "number", "8", "deg", "magnetic variation, east positive"},
    {"terrain_amplitude_m", "number", "60", "m", "terrain hills under the flight (radio altimeter), fading in from 2 to 6 km"},
    {"terrain_wavelength_m", "number", "9000", "m", "wavelength of those hills"},
    {"reference_aoa_deg", "number", "3", "deg", "angle of attack at the reference speed (scales with 1/V^2)"},
    {"reference_aoa_speed_mps", "number", "150", "m/s", "that reference speed"},
    {"other_start_north_m", "number", "20000", "m", "second aircraft (inter-aircraft ranging): start offset north"},
    {"other_start_east_m", "number", "-15000", "m", "its start offset east"},
    {"other_height_m", "number", "2500", "m", "its height"},
    {"other_speed_mps", "number", "140", "m/s", "its speed (straight and level)"},
    {"other_heading_deg", "number", "120", "deg", "its heading"},
};

constexpr KeyDoc kSegment[] = {
    {"kind", "string", "required", "", "taxi, takeoff_roll, climb, level_turn, cruise, descent, approach"},
    {"duration_s", "number", "required", "s", "segment length (a level_turn may give heading_change_deg and bank_deg instead)"},
    {"speed_mps", "number", "100", "m/s", "ground speed on the ground, true airspeed in the air"},
    {"vertical_speed_mps", "number", "0", "m/s", "climb (+) or descent (-) rate"},
    {"turn_rate_degps", "number", "0", "deg/s", "turn rate, positive to the right"},
    {"transition_s", "number", "10", "s", "blend time from the previous segment's values"},
    {"heading_change_deg", "number", "-", "deg", "level_turn only: the heading change (with bank_deg)"},
    {"bank_deg", "number", "-", "deg", "level_turn only: the bank angle, (0, 80)"},
};

constexpr KeyDoc kSensor[] = {
    {"name", "string", "required", "", "snake_case; outputs are <name>.<output> (\"adc.pressure_altitude_m\")"},
    {"type", "string", "required", "", "the model: see the sensor.<type> tables (`hilgate help config sensor.air_data`)"},
    {"seed", "integer", "from the name", "", "the sensor's own seed, mixed with the run seed"},
    {"rate_hz", "number", "0", "Hz", "model output rate; 0: every model tick"},
};

constexpr KeyDoc kFault[] = {
    {"target", "string", "required", "", "a sensor output (\"adc.pressure_altitude_m\") or, for bus faults, a bus or parameter"},
    {"type", "string", "required", "", "bias drift scale noise stuck dropout delay spike quantise intermittent oscillation; bus: ssm parity rate frame_drop frame_delay modbus_exception"},
    {"start_s", "number", "0", "s", "start (simulation time)"},
    {"end_s", "number", "never", "s", "end"},
    {"ramp_s", "number", "0", "s", "ramp in over this long"},
    {"repeat_s", "number", "0", "s", "repeat the window every repeat_s (longer than end_s - start_s); 0: once"},
    {"when", "string", "-", "", "a condition that arms it: \"truth.height_m < 300\" (<, <=, >, >=, ==, !=)"},
    {"event", "string", "-", "", "an event that arms it (a GPIO input trigger: \"touchdown\")"},
};
constexpr KeyDoc kFaultValue[] = {{"value", "number", "required", "output unit (scale: a factor)", "the bias, scale factor, noise sigma or quantum"}};
constexpr KeyDoc kFaultStuck[] = {{"value", "number", "the value at the start", "output unit", "the value it sticks at"}};
constexpr KeyDoc kFaultDrift[] = {{"rate_per_s", "number", "required", "output unit/s", "drift rate"}};
constexpr KeyDoc kFaultDelay[] = {{"delay_s", "number", "required", "s", "the output lags the truth by this much (> 0)"}};
constexpr KeyDoc kFaultSpike[] = {
    {"value", "number", "required", "output unit", "spike amplitude"},
    {"probability", "number", "0", "", "chance of a spike per sample, [0, 1]"},
    {"times_s", "[numbers]", "-", "s", "spikes at these times (probability or times_s)"},
};
constexpr KeyDoc kFaultIntermittent[] = {
    {"on_s", "number", "required", "s", "time the output is there, in each cycle"},
    {"off_s", "number", "required", "s", "time it is dropped, in each cycle"},
};
constexpr KeyDoc kFaultOscillation[] = {
    {"value", "number", "required", "output unit", "amplitude"},
    {"frequency_hz", "number", "required", "Hz", "frequency"},
    {"phase_deg", "number", "0", "deg", "phase at the start"},
};
constexpr KeyDoc kFaultSsm[] = {{"ssm", "integer", "required", "", "the SSM code forced on the words, 0..3"}};
constexpr KeyDoc kFaultProbability[] = {{"probability", "number", "1", "", "chance per word or frame, [0, 1]"}};
constexpr KeyDoc kFaultRate[] = {{"factor", "number", "required", "", "transmit rate multiplied by this (> 0)"}};
constexpr KeyDoc kFaultFrameDelay[] = {{"delay_s", "number", "required", "s", "frames held back this long"}};
constexpr KeyDoc kFaultModbus[] = {{"code", "integer", "required", "", "Modbus exception code returned, 1..255"}};

constexpr KeyDoc kBusCommon[] = {
    {"name", "string", "required", "", "the bus's name, used by bindings"},
    {"kind", "string", "required", "", "a429, can, modbus-server, modbus-client or gpio"},
    {"emulate", "bool", "false", "", "hilgate plays the sensors on this bus from the models (a429 pty, can, modbus-client)"},
    {"readback", "bool", "false", "", "hilgate also reads what it republishes here, as the system under test would (a429 pty, can)"},
};

constexpr KeyDoc kBusA429[] = {
    {"port", "string", "one of port, pty", "", "a serial device (a udev name, see udev/) or an existing pty"},
    {"pty", "string", "one of port, pty", "", "a virtual bus hilgate creates; the slave side appears as this symlink"},
    {"baud", "integer", "115200", "bit/s", "serial speed"},
    {"frame", "string", "\"8N1\"", "", "data bits, parity N/E/O, stop bits"},
    {"flow", "string", "\"none\"", "", "flow control: none, rtscts, xonxoff"},
    {"framing", "string", "\"cobs\"", "", "the converter's framing: cobs, sync7, ascii, raw-le, raw-be"},
    {"label_order", "string", "\"wire\"", "", "wire (integer bit 0 is ARINC bit 1) or readable (low byte reads as the label)"},
    {"byte_order", "string", "\"little\"", "", "byte order of words in the framing: little or big"},
    {"labels", "string", "built in", "", "a label database file (your LRU's ICD; relative to the file it is written in), same format as drivers/arinc429/labels.toml"},
    {"reopen_max_ms", "integer", "5000", "ms", "port only: an unplugged port is reopened with backoff from 100 ms doubling up to this, 10..600000"},
};

constexpr KeyDoc kBusCan[] = {
    {"interface", "string", "required", "", "SocketCAN interface: can0, vcan0"},
    {"fallback", "string", "\"none\"", "", "\"loopback\": the in-process bus when the kernel has no CAN (demos, laptops)"},
    {"node_id", "integer", "1", "", "CANaerospace node id of the frames hilgate sends, 1..255"},
    {"receive_buffer_bytes", "integer", "0", "bytes", "socket receive queue (SO_RCVBUFFORCE as root); 0: the kernel's"},
    {"dbc", "string", "-", "", "a DBC file (relative to the configuration): bindings name message and signal"},
};

constexpr KeyDoc kBusModbusServer[] = {
    {"bind", "string", "\"127.0.0.1\"", "", "address the Modbus TCP server listens on"},
    {"port", "integer", "1502", "", "TCP port, 0..65535"},
};

constexpr KeyDoc kBusModbusClient[] = {
    {"host", "string", "one of host, device", "", "a Modbus TCP device"},
    {"port", "integer", "502", "", "its TCP port"},
    {"device", "string", "one of host, device", "", "a Modbus RTU serial line"},
    {"baud", "integer", "19200", "bit/s", "RTU speed"},
    {"parity", "string", "\"E\"", "", "RTU parity: N, E or O"},
    {"data_bits", "integer", "8", "", "RTU data bits"},
    {"stop_bits", "integer", "1", "", "RTU stop bits"},
    {"rs485", "bool", "false", "", "RTU over RS-485 (RTS toggling)"},
    {"slave", "integer", "1", "", "unit id, 0..247"},
    {"period_ms", "integer", "100", "ms", "poll period (a binding may poll its register at its own period_ms)"},
    {"response_timeout_ms", "integer", "500", "ms", "how long a reply may take"},
    {"retries", "integer", "1", "", "retries of a failed poll"},
    {"stale_after", "integer", "3", "", "failed polls in a row before the device is stale"},
};

constexpr KeyDoc kBusGpio[] = {
    {"consumer", "string", "\"hilgate\"", "", "the consumer name on requested lines (gpioinfo shows it)"},
    {"input", "[[tables]]", "-", "", "[[bus.input]]: a 0/1 parameter source"},
    {"output", "[[tables]]", "-", "", "[[bus.output]]: a line driven by faults"},
    {"pulse", "[[tables]]", "-", "", "[[bus.pulse]]: a drift-free sync pulse"},
};
constexpr KeyDoc kGpioInput[] = {
    {"parameter", "string", "required", "", "the name a source binding uses: { bus = \"discretes\", input = \"wow\" }"},
    {"line", "string", "required", "", "\"chip:line\": gpiochip0:WOW or gpiochip0:17"},
    {"active_low", "bool", "false", "", "the line reads 1 when low"},
    {"bias", "string", "\"as-is\"", "", "as-is, disable, pull-up, pull-down"},
    {"debounce", "string", "\"0ms\"", "duration", "edges closer than this are bounces (\"5ms\", \"200us\")"},
    {"triggers", "table", "-", "", "events it starts: { touchdown = \"rising\" } (rising, falling, both)"},
};
constexpr KeyDoc kGpioOutput[] = {
    {"name", "string", "required", "", "the output's name"},
    {"line", "string", "required", "", "\"chip:line\""},
    {"rest", "integer", "0", "", "the level while no fault it follows is active: 0 or 1"},
    {"active_low", "bool", "false", "", "1 drives the line low"},
    {"drive", "string", "\"push-pull\"", "", "push-pull, open-drain, open-source"},
    {"follow_faults", "[strings]", "-", "", "targets or fault names (\"drift adc.pressure_altitude_m\") that flip it"},
    {"any_fault", "bool", "false", "", "flip while any fault is active"},
};
constexpr KeyDoc kGpioPulse[] = {
    {"name", "string", "required", "", "the pulse's name"},
    {"line", "string", "required", "", "\"chip:line\""},
    {"rate_hz", "number", "required", "Hz", "pulse rate"},
    {"width", "string", "required", "duration", "pulse width (\"1ms\")"},
    {"active_low", "bool", "false", "", "the pulse drives the line low"},
    {"suppress_faults", "[strings]", "-", "", "faults during which no pulse is sent"},
};

constexpr KeyDoc kParameter[] = {
    {"name", "string", "required", "", "the parameter's name (status, record, MQTT topics)"},
    {"model", "string", "required unless source", "", "its reference: <sensor>.<output>"},
    {"circular", "bool", "false", "", "an angle in degrees that wraps at 360 (heading, track)"},
    {"source", "binding", "-", "", "where it is read: { bus = \"...\", ... } (the binding.* tables)"},
    {"publish", "binding or [bindings]", "-", "", "where the corrected value is republished"},
    {"gate_sigma", "number", "5", "sigma", "k: a sample is rejected when |residual| > k sigma"},
    {"ratio_tau_s", "number", "1", "s", "time constant of the filtered test ratio"},
    {"confirm_s", "number", "0.5", "s", "SUSPECT becomes FAILED after this long rejected"},
    {"recover_s", "number", "3", "s", "FAILED becomes OK after this long accepted"},
    {"stale_factor", "number", "2", "", "stale when no sample for stale_factor x the stream's max interval (>= 1)"},
    {"frozen_samples", "integer", "0", "", "identical raw words in a row that count as frozen; 0: off"},
    {"remove_bias", "bool", "true", "", "learn the bias while healthy and republish measured - bias"},
    {"bias_tau_s", "number", "30", "s", "window of the bias estimate"},
    {"on_failed", "string", "\"substitute\"", "", "when FAILED: substitute (a [[fusion]]'s value, else the reference), hold, pass"},
    {"failed_status", "string", "\"ncd\"", "", "how a FAILED value is marked: ncd, failure_warning, test, normal"},
    {"while_unsettled", "string", "\"pause\"", "", "while its [[stimulus]] is not at set-point: pause or validate"},
};

constexpr KeyDoc kBindingA429[] = {
    {"label", "string", "required", "", "octal label: \"203\""},
    {"equipment", "string", "\"\"", "", "equipment of the label database row (165 is BCD from \"radio_altimeter\", BNR from \"gnss\")"},
    {"sdi", "integer", "-", "", "SDI, 0..3: a source accepts only this SDI, a publish binding sends it (default 0)"},
    {"channel", "integer", "0", "", "converter channel"},
};
constexpr KeyDoc kBindingCanSource[] = {
    {"id", "integer", "one of id, name, message", "", "CANaerospace identifier, 0..2047"},
    {"name", "string", "-", "", "CANaerospace standard parameter name (body_pitch_angle ...)"},
    {"type", "string", "\"FLOAT\"", "", "CANaerospace data type: FLOAT, LONG, SHORT, ..."},
    {"unit", "string", "the standard's / the DBC's", "", "the bus unit, converted to the model's SI unit"},
    {"message", "string or integer", "-", "", "DBC message name or id (bus with dbc = ...)"},
    {"signal", "string", "-", "", "DBC signal name"},
    {"min_interval_ms", "number", "0", "ms", "frames faster than this are counted"},
    {"max_interval_ms", "number", "0", "ms", "stale after stale_factor x this; 0: no staleness check"},
};
constexpr KeyDoc kBindingCanPublish[] = {
    {"id", "integer", "one of id, name, message", "", "CANaerospace identifier, 0..2047"},
    {"name", "string", "-", "", "CANaerospace standard parameter name"},
    {"type", "string", "\"FLOAT\"", "", "CANaerospace data type"},
    {"unit", "string", "the standard's / the DBC's", "", "the bus unit"},
    {"message", "string or integer", "-", "", "DBC message name or id"},
    {"signal", "string", "-", "", "DBC signal name; the message goes out with its other signals at their last values"},
};
constexpr KeyDoc kBindingModbusServer[] = {
    {"address", "integer", "required", "", "register address"},
    {"table", "string", "\"holding\"", "", "holding or input"},
    {"type", "string", "\"f32\"", "", "u16, i16, u32, i32, f32, u64, i64, f64"},
    {"order", "string", "\"ABCD\"", "", "word order: ABCD, CDAB, BADC, DCBA"},
    {"scale", "number", "1", "", "register = (value - offset) / scale, in the bus unit"},
    {"offset", "number", "0", "", "see scale"},
    {"unit", "string", "the model's", "", "the bus unit (ft, kt, ...)"},
    {"health_address", "integer", "-", "", "a holding register carrying health: 0 OK, 1 SUSPECT, 2 FAILED"},
};
constexpr KeyDoc kBindingModbusClientSource[] = {
    {"address", "integer", "required", "", "register address"},
    {"table", "string", "\"holding\"", "", "holding, input, coil, discrete"},
    {"type", "string", "\"f32\" (bool on coil, discrete)", "", "bool, u16, i16, u32, i32, f32, u64, i64, f64"},
    {"order", "string", "\"ABCD\"", "", "word order: ABCD, CDAB, BADC, DCBA"},
    {"scale", "number", "1", "", "value = register x scale + offset"},
    {"offset", "number", "0", "", "see scale"},
    {"unit", "string", "the model's", "", "the device unit"},
    {"period_ms", "integer", "the bus's", "ms", "poll this register at its own period"},
};
constexpr KeyDoc kBindingModbusClientPublish[] = {
    {"address", "integer", "required", "", "register address (a set-point the device takes)"},
    {"table", "string", "\"holding\"", "", "holding or coil"},
    {"type", "string", "\"f32\"", "", "u16, i16, u32, i32, f32, u64, i64, f64"},
    {"order", "string", "\"ABCD\"", "", "word order: ABCD, CDAB, BADC, DCBA"},
    {"scale", "number", "1", "", "register = (value - offset) / scale"},
    {"offset", "number", "0", "", "see scale"},
    {"unit", "string", "the model's", "", "the device unit"},
};
constexpr KeyDoc kBindingGpio[] = {
    {"input", "string", "required", "", "the parameter name of a [[bus.input]] on this bus"},
};

constexpr KeyDoc kMqtt[] = {
    {"host", "string", "\"localhost\"", "", "the broker"},
    {"port", "integer", "1883", "", "1..65535 (8883 is the usual TLS port)"},
    {"username", "string", "-", "", "broker user"},
    {"password", "string", "-", "", "its password (prefer password_env)"},
    {"password_env", "string", "-", "", "an environment variable holding the password, read at start-up, never printed"},
    {"client_id", "string", "\"hilgate-<bench>\"", "", "MQTT client id"},
    {"tls_ca_file", "string", "-", "", "CA certificate that signed the broker's (turns TLS on)"},
    {"tls_ca_dir", "string", "-", "", "or a directory of CA certificates"},
    {"tls_cert_file", "string", "-", "", "client certificate (with tls_key_file)"},
    {"tls_key_file", "string", "-", "", "its key"},
    {"tls_insecure", "bool", "false", "", "skip the broker host name check (test brokers only)"},
    {"topic_prefix", "string", "\"hilgate\"", "", "topics are <prefix>/<bench>/...; no wildcards"},
    {"rate_hz", "number", "10", "Hz", "per parameter at most; a health change is always sent"},
    {"heartbeat_s", "number", "1", "s", "period of the retained <prefix>/<bench>/status"},
    {"keepalive_s", "integer", "10", "s", "MQTT keepalive, >= 5 (the last will fires after 1.5 x this)"},
    {"commands", "bool", "true", "", "take commands on <prefix>/<bench>/cmd/<verb>"},
};

constexpr KeyDoc kWeb[] = {
    {"address", "string", "\"127.0.0.1\"", "", "an IPv4 literal; another than 127.x.x.x needs token_file or token_env"},
    {"port", "integer", "8080", "", "1..65535; 0: any free port"},
    {"token_file", "string", "-", "", "the run's token, first line of this file (at least 16 characters)"},
    {"token_env", "string", "-", "", "or an environment variable holding it (HILGATE_WEB_TOKEN when neither is set)"},
    {"stream_hz", "number", "20", "Hz", "/api/stream frames per second, 10..20"},
    {"history_s", "number", "600", "s", "what a late joiner receives first, up to 3600"},
};

constexpr KeyDoc kFusionAltitude[] = {
    {"type", "string", "required", "", "\"altitude\": the baro + radio altimeter blend"},
    {"baro", "string", "required", "", "the barometric altitude [[parameter]]"},
    {"radio", "string", "required", "", "the radio height [[parameter]]"},
    {"max_age_s", "number", "0.5", "s", "input samples older than this are not used"},
    {"max_radio_height_m", "number", "500", "m", "the radio altimeter is used below this height"},
    {"bias_random_walk_mps", "number", "0.2", "m/sqrt(s)", "growth of the baro error's sigma"},
    {"initial_bias_sigma_m", "number", "50", "m", "baro error sigma at the start"},
    {"baro_noise_sigma_m", "number", "3", "m", "baro white noise"},
    {"radio_sigma_m", "number", "0.5", "m", "radio altimeter sigma at zero height"},
    {"radio_sigma_percent", "number", "1.5", "%", "plus this share of the height"},
};
constexpr KeyDoc kFusionInsGnss[] = {
    {"type", "string", "required", "", "\"ins_gnss\": the INS + GNSS Kalman filter"},
    {"ins_latitude", "string", "required", "", "the INS latitude [[parameter]]"},
    {"ins_longitude", "string", "required", "", "the INS longitude [[parameter]]"},
    {"gnss_latitude", "string", "required", "", "the GNSS latitude [[parameter]]"},
    {"gnss_longitude", "string", "required", "", "the GNSS longitude [[parameter]]"},
    {"max_age_s", "number", "2", "s", "input samples older than this are not used"},
    {"update_interval_s", "number", "1", "s", "at most one filter update per interval (a GNSS fix rate)"},
    {"gnss_position_sigma_m", "number", "4", "m", "GNSS position sigma"},
    {"accel_noise_mps2", "number", "0.002", "m/s^2/sqrt(Hz)", "white acceleration error density"},
    {"gyro_noise_radps", "number", "1e-6", "rad/s/sqrt(Hz)", "white tilt-rate density"},
    {"azimuth_noise_radps", "number", "2e-6", "rad/s/sqrt(Hz)", "azimuth error random walk"},
    {"initial_position_sigma_m", "number", "50", "m", "initial position sigma"},
    {"initial_velocity_sigma_mps", "number", "0.5", "m/s", "initial velocity sigma"},
    {"initial_tilt_sigma_rad", "number", "2e-4", "rad", "initial tilt sigma"},
    {"initial_azimuth_sigma_rad", "number", "2e-3", "rad", "initial azimuth sigma"},
};

constexpr KeyDoc kStimulus[] = {
    {"name", "string", "required", "", "the device's name in status, summary and record"},
    {"profile", "string", "required", "", "a shipped profile (hilgate help stimulus) or a profile file"},
    {"tcp", "string", "one of tcp, serial", "", "\"HOST[:PORT]\": a raw SCPI socket, or Modbus TCP for a Modbus profile (port: the profile's default_port)"},
    {"serial", "string", "one of tcp, serial", "", "a serial port or pty (Modbus RTU for a Modbus profile)"},
    {"baud", "integer", "9600", "bit/s", "serial only"},
    {"frame", "string", "\"8N1\"", "", "serial only: data bits, parity, stop bits (\"8E1\" for a Modbus profile)"},
    {"slave", "integer", "1", "", "Modbus profiles only: the unit id, 1..247"},
    {"rate_hz", "number", "10", "Hz", "set-point cycles per second, (0, 1000]"},
    {"verify", "bool", "true", "", "check the error queue and read each set-point back"},
    {"reconnect_max_s", "number", "5", "s", "reconnect backoff doubles from 0.25 s up to this"},
    {"quantity", "tables", "required", "", "[stimulus.quantity.<profile quantity>] for each quantity commanded"},
};
constexpr KeyDoc kStimulusQuantity[] = {
    {"setpoint", "string", "the profile quantity's truth", "", "\"truth.<quantity>\"; its unit is the device unit's SI unit"},
    {"rate", "number", "the profile's max_rate", "profile rate_unit", "slew rate, sent once at start and read back (0: not sent)"},
    {"tolerance", "number", "the profile's", "device unit", "at set-point when within it"},
    {"dwell_s", "number", "1", "s", "time at set-point before it counts as settled"},
    {"max_wait_s", "number", "30", "s", "time unsettled before it is a stimulus fault"},
    {"truth", "bool", "true where the bench truth takes it", "", "its measured value replaces the truth quantity for every model"},
    {"feeds", "[strings]", "-", "", "parameters whose validation pauses while it is unsettled"},
};

constexpr KeyDoc kCampaign[] = {
    {"name", "string", "\"campaign\"", "", "names the outputs"},
    {"seeds", "[integers]", "the bench seed", "", "run seeds; each matrix cell runs once per seed"},
    {"repeats", "integer", "-", "", "or seeds 1..repeats"},
    {"duration_s", "number", "the bench's", "s", "length of each cell"},
};
constexpr KeyDoc kAcceptance[] = {
    {"max_ttd_s", "number", "10", "s", "a fault counts as detected when FAILED within this after the injection"},
    {"false_alarms", "integer", "0", "", "FAILED transitions no fault explains, allowed per cell"},
    {"p_detect", "number", "1", "", "detection probability a row needs, [0, 1]"},
};
constexpr KeyDoc kMatrix[] = {
    {"target", "string", "one of target, targets", "", "a sensor output"},
    {"targets", "[strings]", "-", "", "several outputs, one row each"},
    {"type", "string", "required", "", "a [[fault]] type"},
    {"magnitudes", "[numbers]", "required for types with a magnitude", "", "values of the type's magnitude key"},
    {"magnitude_key", "string", "the type's", "", "which key the magnitudes set (drift: rate_per_s; bias: value; ssm: ssm ...)"},
    {"start_s", "number or [numbers]", "required", "s", "fault start times, one row each"},
    {"for_s", "number", "60", "s", "fault window length"},
    {"fault", "table", "-", "", "further [[fault]] keys for every generated fault"},
    {"acceptance", "table", "[acceptance]", "", "this matrix's own acceptance (the acceptance keys)"},
};
constexpr KeyDoc kSearch[] = {
    {"target", "string", "required", "", "a sensor output"},
    {"type", "string", "required", "", "a [[fault]] type"},
    {"from", "number", "required", "", "smallest magnitude tried"},
    {"to", "number", "required", "", "largest magnitude tried"},
    {"resolution", "number", "required", "", "bisect until the interval is this narrow"},
    {"within_s", "number", "[acceptance] max_ttd_s", "s", "detected within this"},
    {"start_s", "number", "required", "s", "fault start"},
    {"for_s", "number", "60", "s", "fault window length"},
    {"magnitude_key", "string", "the type's", "", "which key the magnitude sets"},
    {"p_detect", "number", "[acceptance] p_detect", "", "detection probability required"},
    {"fault", "table", "-", "", "further [[fault]] keys"},
};
constexpr KeyDoc kSut[] = {
    {"parameter", "string", "one of parameter, topic", "", "the bench [[parameter]] the SUT's output is read as (a source on a bus hilgate does not emulate)"},
    {"topic", "string", "-", "", "or an MQTT topic (filter) on the bench's [mqtt] broker: a number, true/false or JSON {\"value\": ...}"},
    {"condition", "string", "required", "", "when the SUT has reacted: \"ssm == failure_warning\", \"bit 12 == 1\", \"value > 0\""},
    {"window_s", "number", "each row's for_s", "s", "how long after the injection a reaction is waited for"},
};

constexpr TableDoc kTables[] = {
    {"configuration", "(top level)", "the configuration", "the tables of a bench file", kTopLevel},
    {"bench", "[bench]", "[bench]", "the run", kBench},
    {"truth", "[truth]", "[truth]", "the true flight the models see", kTruth},
    {"truth.segment", "[[truth.segment]]", "a [[truth.segment]]", "one segment of a flight profile", kSegment},
    {"sensor", "[[sensor]]", "a [[sensor]]", "a reference model; its type's own keys are in sensor.<type>", kSensor},
    {"fault", "[[fault]]", "a [[fault]]", "the keys every fault takes; its type's own keys are in fault.<type>", kFault},
    {"fault.bias", "[[fault]] type = \"bias\"", "for a 'bias' fault", "a constant offset", kFaultValue},
    {"fault.scale", "[[fault]] type = \"scale\"", "for a 'scale' fault", "a scale factor: output x value", kFaultValue},
    {"fault.noise", "[[fault]] type = \"noise\"", "for a 'noise' fault", "extra white noise of sigma value", kFaultValue},
    {"fault.quantise", "[[fault]] type = \"quantise\"", "for a 'quantise' fault", "the output rounded to value", kFaultValue},
    {"fault.drift", "[[fault]] type = \"drift\"", "for a 'drift' fault", "an offset growing at rate_per_s", kFaultDrift},
    {"fault.stuck", "[[fault]] type = \"stuck\"", "for a 'stuck' fault", "the output frozen", kFaultStuck},
    {"fault.dropout", "[[fault]] type = \"dropout\"", "for a 'dropout' fault", "no output at all (no keys of its own)", {}},
    {"fault.delay", "[[fault]] type = \"delay\"", "for a 'delay' fault", "the output lags", kFaultDelay},
    {"fault.spike", "[[fault]] type = \"spike\"", "for a 'spike' fault", "single-sample spikes", kFaultSpike},
    {"fault.intermittent", "[[fault]] type = \"intermittent\"", "for a 'intermittent' fault", "dropouts switching on and off", kFaultIntermittent},
    {"fault.oscillation", "[[fault]] type = \"oscillation\"", "for a 'oscillation' fault", "a sine added", kFaultOscillation},
    {"fault.ssm", "[[fault]] type = \"ssm\"", "for a 'ssm' fault", "bus: the ARINC-429 SSM forced", kFaultSsm},
    {"fault.parity", "[[fault]] type = \"parity\"", "for a 'parity' fault", "bus: ARINC-429 parity corrupted", kFaultProbability},
    {"fault.rate", "[[fault]] type = \"rate\"", "for a 'rate' fault", "bus: transmit rate changed", kFaultRate},
    {"fault.frame_drop", "[[fault]] type = \"frame_drop\"", "for a 'frame_drop' fault", "bus: words or frames dropped", kFaultProbability},
    {"fault.frame_delay", "[[fault]] type = \"frame_delay\"", "for a 'frame_delay' fault", "bus: frames delayed", kFaultFrameDelay},
    {"fault.modbus_exception", "[[fault]] type = \"modbus_exception\"", "for a 'modbus_exception' fault", "bus: the Modbus server answers with an exception", kFaultModbus},
    {"bus", "[[bus]]", "a [[bus]] entry", "the keys every bus takes; its kind's own keys are in bus.<kind>", kBusCommon},
    {"bus.a429", "[[bus]] kind = \"a429\"", "an a429 bus", "a serial ARINC-429 converter, real or virtual (pty)", kBusA429},
    {"bus.can", "[[bus]] kind = \"can\"", "a can bus", "CANaerospace or DBC signals on SocketCAN", kBusCan},
    {"bus.modbus-server", "[[bus]] kind = \"modbus-server\"", "a modbus-server bus", "a Modbus TCP server hilgate serves values and health on", kBusModbusServer},
    {"bus.modbus-client", "[[bus]] kind = \"modbus-client\"", "a modbus-client bus", "a Modbus TCP or RTU device hilgate polls", kBusModbusClient},
    {"bus.gpio", "[[bus]] kind = \"gpio\"", "[gpio]", "GPIO discretes through libgpiod", kBusGpio},
    {"bus.input", "[[bus.input]]", "a [[gpio.input]] entry", "a GPIO input: a 0/1 parameter source, edges as fault triggers", kGpioInput},
    {"bus.output", "[[bus.output]]", "a [[gpio.output]] entry", "a GPIO output that follows faults", kGpioOutput},
    {"bus.pulse", "[[bus.pulse]]", "a [[gpio.pulse]] entry", "a GPIO sync pulse", kGpioPulse},
    {"parameter", "[[parameter]]", "a [[parameter]] entry", "one value: reference, source, republished copies, gates, correction", kParameter},
    {"binding.a429", "source / publish on an a429 bus", "a binding on an a429 bus", "an ARINC-429 label", kBindingA429},
    {"binding.can.source", "source on a can bus", "a source binding on a can bus", "a CANaerospace id or a DBC signal", kBindingCanSource},
    {"binding.can.publish", "publish on a can bus", "a publish binding on a can bus", "a CANaerospace id or a DBC signal", kBindingCanPublish},
    {"binding.modbus-server.publish", "publish on a modbus-server bus", "a publish binding on a modbus-server bus", "a register (or two, four) of hilgate's server", kBindingModbusServer},
    {"binding.modbus-client.source", "source on a modbus-client bus", "a source binding on a modbus-client bus", "a register polled from the device", kBindingModbusClientSource},
    {"binding.modbus-client.publish", "publish on a modbus-client bus", "a publish binding on a modbus-client bus", "a register written to the device", kBindingModbusClientPublish},
    {"binding.gpio.source", "source on a gpio bus", "a source binding on a gpio bus", "a GPIO input", kBindingGpio},
    {"mqtt", "[mqtt]", "[mqtt]", "an MQTT broker", kMqtt},
    {"record", "[record]", "[record]", "the record's write failures (a full disk)", kRecord},
    {"web", "[web]", "[web]", "the live web console (docs/web-console.md)", kWeb},
    {"fusion.altitude", "[[fusion]] type = \"altitude\"", "an altitude [[fusion]]", "baro + radio altimeter blend", kFusionAltitude},
    {"fusion.ins_gnss", "[[fusion]] type = \"ins_gnss\"", "an ins_gnss [[fusion]]", "INS + GNSS Kalman filter (latitude, longitude)", kFusionInsGnss},
    {"stimulus", "[[stimulus]]", "a [[stimulus]] entry", "a test set or rate table commanded from the truth", kStimulus},
    {"stimulus.quantity", "[stimulus.quantity.NAME]", "a [stimulus.quantity.NAME] table", "one quantity a stimulus commands", kStimulusQuantity},
    {"campaign", "[campaign]", "[campaign]", "campaign file: seeds and duration", kCampaign},
    {"acceptance", "[acceptance]", "an acceptance table", "campaign file: when a row passes (also [matrix.acceptance])", kAcceptance},
    {"matrix", "[[matrix]]", "a [[matrix]] entry", "campaign file: a fault matrix", kMatrix},
    {"search", "[[search]]", "a [[search]] entry", "campaign file: the smallest detectable magnitude", kSearch},
    {"sut", "[sut]", "[sut]", "campaign file: the system under test judges, live in real time", kSut},
};
// clang-format on

std::string number_text(double v) {
    return fmt::format("{}", v);
}

struct Registry {
    std::deque<std::string> text;          // owns the generated strings
    std::deque<std::vector<KeyDoc>> keys;  // one per sensor type
    std::vector<TableDoc> tables;
    Registry() {
        tables.assign(std::begin(kTables), std::end(kTables));
        for (const auto& type : models::sensor_types()) {
            auto& list = keys.emplace_back();
            for (const auto& p : type.params)
                list.push_back(
                    {p.name, "number", text.emplace_back(number_text(p.default_value)), "", p.doc});
            const auto& id = text.emplace_back("sensor." + std::string(type.type));
            const auto& heading = text.emplace_back("[[sensor]] type = \"" + std::string(type.type) + "\"");
            const auto& what = text.emplace_back("for sensor type '" + std::string(type.type) + "'");
            tables.push_back({id, heading, what, type.summary, list});
        }
    }
};

const Registry& registry() {
    static const Registry r;
    return r;
}

std::string cell(std::string_view s) {
    std::string out;
    for (char c : s) out += c == '|' ? std::string("\\|") : std::string(1, c);
    return out;
}

}  // namespace

std::span<const TableDoc> config_tables() {
    return registry().tables;
}

const TableDoc* find_config_table(std::string_view id) {
    for (const auto& t : config_tables())
        if (t.id == id) return &t;
    return nullptr;
}

const TableDoc& config_table(std::string_view id) {
    if (const TableDoc* t = find_config_table(id)) return *t;
    throw std::logic_error("no configuration table '" + std::string(id) +
                           "' in bridge/config/config_keys.cpp");
}

std::vector<std::string_view> key_names(const TableDoc& table) {
    std::vector<std::string_view> out;
    for (const auto& k : table.keys) out.push_back(k.key);
    return out;
}

std::string config_reference(std::string_view id, bool markdown) {
    std::string out;
    if (id.empty()) {
        out += "hilgate help config [TABLE] - every table and key of a bench (and campaign) file\n\n";
        for (const auto& t : config_tables())
            out += fmt::format("  {:<30} {:<36} {}\n", t.id, t.heading, t.summary);
        out +=
            "\n`hilgate help config TABLE` lists a table's keys: type, default, unit, meaning.\n"
            "docs/configuration.md is the same reference with examples.\n";
        return out;
    }
    const TableDoc* t = find_config_table(id);
    if (!t) return out;
    if (markdown) {
        out += "| key | type | default | unit | meaning |\n|---|---|---|---|---|\n";
        for (const auto& k : t->keys)
            out += fmt::format("| `{}` | {} | {} | {} | {} |\n", k.key, cell(k.type), cell(k.default_value),
                               cell(k.unit), cell(k.meaning));
        return out;
    }
    out += fmt::format("{}  ({})\n{}\n\n", t->heading, t->id, t->summary);
    if (t->keys.empty()) out += "  (no keys of its own)\n";
    std::size_t key_width = 0, type_width = 0, default_width = 0;  // columns as wide as the table's longest
    for (const auto& k : t->keys) {
        key_width = std::max(key_width, k.key.size());
        type_width = std::max(type_width, k.type.size());
        default_width = std::max(default_width, k.default_value.size());
    }
    for (const auto& k : t->keys) {
        std::string unit = k.unit.empty() ? "" : " [" + std::string(k.unit) + "]";
        out += fmt::format("  {:<{}}  {:<{}}  {:<{}}  {}{}\n", k.key, key_width, k.type, type_width,
                           k.default_value, default_width, k.meaning, unit);
    }
    return out;
}

}  // namespace hilgate::config
