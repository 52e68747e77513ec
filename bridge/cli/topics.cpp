// `hilgate help <topic>`: references that are not one command's manual (configuration keys, stimulus profiles).
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "bridge/cli/command.hpp"
#include "bridge/config/config_keys.hpp"

namespace hilgate::cli {

namespace {

std::string stimulus_topic() {
    return R"(hilgate help stimulus - [[stimulus]] devices and their profiles (the closed loop)

A [[stimulus]] is bench equipment hilgate commands from the truth: a pitot-static test set, a pressure
controller, a rate table. Each runs on a worker thread of its own (hg-stimulus), never on the frame path.
At rate_hz it takes each quantity's latest set-point (from the profile or CSV truth), clamps it to the
profile's limits and maximum rate, rounds it to the quantity's resolution, sends it, then (verify) checks the
error queue and reads the set-point back; it reads the actual value and the status, and judges whether the
quantity is at its set-point. The measured value becomes the truth the models see; the parameters a quantity
feeds are not judged while it is not settled (samples recorded with reasons bit `stimulus`). A device that
does not answer, answers garbage or drops the link is FAILED, and reconnected with backoff. The safe state is
sent at the end of the run, on Ctrl-C / SIGTERM, on an error after start-up, and after a failure.

[[stimulus]] KEYS
  name              text, required        the device's name in status, summary and record
  profile           text, required        a shipped profile (druck-adts405, druck-pace, laversab-6300,
                                          acutrol-rate-table, acutrol-rate-table-rate,
                                          modbus-pressure-controller) or a profile file (a path; relative to
                                          the bench)
  tcp               "HOST[:PORT]"         a raw SCPI socket, or Modbus TCP for a Modbus profile; the port
                                          defaults to the profile's default_port
  serial            "/dev/..."            or a serial port / pty (one of tcp and serial); Modbus RTU for a
                                          Modbus profile
  baud              integer, 9600         serial only
  frame             "8N1"                 serial only: data bits, parity N/E/O, stop bits ("8E1" for Modbus RTU)
  slave             integer, 1            Modbus profiles only: the unit id (1..247)
  rate_hz           number, 10            set-point cycles per second (0..1000)
  verify            bool, true            check the error queue and read each set-point back
  reconnect_max_s   number, 5             reconnect backoff doubles from 0.25 s up to this
  quantity          tables                [stimulus.quantity.<profile quantity>] for each one commanded

[stimulus.quantity.NAME] KEYS
  setpoint          "truth.<quantity>"    what it follows; default: the profile quantity's truth. Its unit must
                                          be the device unit's SI unit (ft -> m, kt -> m/s, mbar -> Pa, deg)
  rate              number                slew rate in the profile's rate_unit, sent once at start and read
                                          back; default: the profile's max_rate (0: not sent)
  tolerance         number                device units: at set-point when within it (default: the profile's);
                                          the profile's settled_mask or measure_flag, when given, decide instead
  dwell_s           number, 1             run seconds at set-point before it counts as settled
  max_wait_s        number, 30            run seconds unsettled before it is a stimulus fault (summary)
  truth             bool                  its measured value replaces the truth quantity for every model
                                          (pressure_altitude_m, static_pressure_pa, cas_mps, vertical_speed_mps,
                                          heading_deg, pitch_deg, roll_deg; the derived ones follow); default
                                          true for those, false for any other set-point (a table's rate)
  feeds             [parameter names]     whose validation pauses while it is not settled or the device is
                                          not running ([[parameter]] while_unsettled = "validate" opts out)

PROFILE KEYS (a TOML file; the shipped ones are in bridge/stimulus/profiles/)
  name, description    text                 the profile's name (as selected) and what it is
  transport            "scpi" | "modbus"    text lines, or register expressions over Modbus (below)
  terminator           "lf" | "cr" | "crlf" what ends a command; replies may end with any
  default_port         integer, 5025        the TCP port when the bench gives none (502 for Modbus)
  timeout_ms           integer, 500         how long a query may take
  echo_header          bool, false          replies may start with the command's header (":SENS:PRES 1.2")
  identify             text                 a query run first (*IDN?); its answer is shown in status
  init                 [text]               commands sent on connect
  control, measure, hold   text             mode commands (control is sent after init and rates)
  error_query          text                 SYST:ERR?: a reply whose leading integer is 0 is no error
  status_query         text                 an integer of status bits (settled_mask)
  safe                 [text], required     the safe-state sequence (go to ground, mode off)
  safe_query, safe_reply   text             optional confirmation that the safe state is reached
  [[quantity]]         tables               what the device applies:
    name               text                 as named in [stimulus.quantity.NAME]
    truth              text                 the truth quantity it realises by default
    unit, rate_unit    units                device units (ft, kt, mbar, deg, ...) and of its slew rate
    set                "... {value} ..."    the set-point command
    set_query          text                 reads the set-point back
    rate, rate_query   "... {rate} ...", text   the slew-rate command and its read-back
    measure            text                 reads the actual value
    measure_flag       bool, false          the measure reply is "value, flag": 1 = in limits
    min, max           numbers              device limits; set-points are clamped (counted as clamped)
    max_rate           number               in rate units; set-point steps are limited (rate_limited)
    settled_mask       integer              status bits meaning at set-point
    tolerance          number               hilgate's own at-set-point band (device units)
    resolution         number, 0.01         set-points are rounded to it and read back within half of it

MODBUS PROFILES (transport = "modbus")
  Commands are register writes and queries are register reads, TABLE:ADDRESS[:TYPE[:ORDER]][*SCALE][ = VALUE]:
    holding:0:f32 = {value}    write a set-point (holding registers: FC 6 / 16; coils: FC 5)
    input:0:f32:CDAB           read a value (any table: coil, discrete, input, holding)
    input:10                   a status word (TYPE defaults to u16 for registers, bool for coils)
    holding:4:i16*0.1 = {value}   a scaled integer register: engineering = raw x 0.1
  An exception response is the device refusing the command (counted in device_errors, as a SCPI error
  queue); identify, error_query, echo_header, terminator and measure_flag are for SCPI profiles only. Every
  expression is checked when the profile is loaded.

Every shipped profile was written from the public manual's command list: check it against your unit's
own manual before use. `hilgate emulate testset --profile NAME` plays any profile's instrument.
COUNTERS (status, `hilgate ctl SOCKET status` under "stimuli", the record's stimulus table)
  cycles, commands, replies, no_answer, garbage, device_errors (refused), mismatches (read back wrong),
  link_errors, clamped, rate_limited, reconnects, failures, events_dropped, safe_sent.
)";
}

// `hilgate help config [TABLE] [--markdown]`, and `--keys`: "TABLE KEY" per line, for the documentation test.
std::string config_topic(std::span<const std::string_view> args) {
    std::string_view table;
    bool markdown = false, keys = false;
    for (auto a : args) {
        if (a == "--markdown") markdown = true;
        else if (a == "--keys") keys = true;
        else if (a.starts_with("-") || !table.empty()) throw UsageError("usage: hilgate help config [TABLE] [--markdown | --keys]");
        else table = a;
    }
    if (keys) {
        std::string out;
        for (const auto& t : config::config_tables())
            if (table.empty() || t.id == table)
                for (const auto& k : t.keys) out += std::string(t.id) + " " + std::string(k.key) + "\n";
        return out;
    }
    if (!table.empty() && !config::find_config_table(table))
        throw UsageError("no configuration table '" + std::string(table) + "' (see `hilgate help config`)");
    return config::config_reference(table, markdown);
}

}  // namespace

std::optional<std::string> help_topic(std::string_view name, std::span<const std::string_view> args) {
    if (name == "stimulus") return stimulus_topic();
    if (name == "config") return config_topic(args);
    return std::nullopt;
}

}  // namespace hilgate::cli
