#include "bridge/cli/command.hpp"

#include <CLI/CLI.hpp>
#include <array>
#include <iostream>

namespace hilgate::cli {

// One declaration and one table row per command; the manuals live beside each command's code.
int run_a429(int argc, char** argv);
std::string a429_manual();
int run_run(int argc, char** argv);
std::string run_manual();
int run_demo(int argc, char** argv);
std::string demo_manual();
int run_check(int argc, char** argv);
int run_ctl(int argc, char** argv);
std::string ctl_manual();
std::string check_manual();
int run_emulate(int argc, char** argv);
std::string emulate_manual();
int run_gpio(int argc, char** argv);
std::string gpio_manual();
int run_monitor(int argc, char** argv);
std::string monitor_manual();
int run_modbus(int argc, char** argv);
std::string modbus_manual();
int run_ports(int argc, char** argv);
std::string ports_manual();
int run_simulate(int argc, char** argv);
std::string simulate_manual();
int run_gnss(int argc, char** argv);
std::string gnss_manual();
int run_report(int argc, char** argv);
std::string report_manual();
int run_export(int argc, char** argv);
std::string export_manual();
int run_replay(int argc, char** argv);
std::string replay_manual();
int run_identify(int argc, char** argv);
std::string identify_manual();
int run_campaign(int argc, char** argv);
std::string campaign_manual();

namespace {
const std::array kCommands{
    Command{"run", "run a bench: validate, correct, inject faults, republish", run_manual, run_run},
    Command{"demo", "the built-in default bench on virtual buses (no hardware)", demo_manual, run_demo},
    Command{"check", "validate a configuration without opening devices", check_manual, run_check},
    Command{"ctl", "control a running bench: status, list, inject and clear faults", ctl_manual, run_ctl},
    Command{"a429", "encode and decode ARINC-429 words through the label database", a429_manual, run_a429},
    Command{"emulate", "run an emulated sensor / converter on a real or virtual bus", emulate_manual,
            run_emulate},
    Command{"gpio", "GPIO discretes: list chips and lines, get, set, watch edges", gpio_manual, run_gpio},
    Command{"monitor", "live table of a bus: rates, values, error counters", monitor_manual, run_monitor},
    Command{"modbus", "poll Modbus devices (RTU/TCP) with the gateway's client: values, counters, jitter",
            modbus_manual, run_modbus},
    Command{"ports", "list serial ports with their USB VID:PID and serial number", ports_manual, run_ports},
    Command{"simulate", "run the truth and the sensor models offline into a CSV", simulate_manual,
            run_simulate},
    Command{"gnss", "solve a GNSS epoch: pseudoranges -> position, clock, velocity, DOPs", gnss_manual,
            run_gnss},
    Command{"report", "HTML report and JSON summary of a recorded run (RUN.db)", report_manual, run_report},
    Command{"export", "a recorded run (RUN.db) as CSV tables, ARINC-429 word text or a candump log",
            export_manual, run_export},
    Command{"replay", "re-validate a recorded run against the models, or play a candump log onto CAN buses",
            replay_manual, run_replay},
    Command{"identify",
            "what a sensor is: dynamics, errors, Allan deviation, graded against its model and the seed",
            identify_manual, run_identify},
    Command{"campaign", "fault matrices judged in-process: P_D, time to detect, false alarms, JUnit",
            campaign_manual, run_campaign},
};
}  // namespace

std::span<const Command> commands() {
    return kCommands;
}

const Command* find_command(std::string_view name) {
    for (const auto& command : kCommands)
        if (command.name == name) return &command;
    return nullptr;
}

bool parse(CLI::App& app, int argc, char** argv, const std::string& manual) {
    app.set_help_flag();  // --help shows the manual, not CLI11's generated text
    bool help = false;
    app.add_flag("-h,--help", help, "show the manual");
    app.allow_extras(false);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        if (help) {
            std::cout << manual;
            return false;
        }
        throw UsageError(e.what());
    }
    if (help) {
        std::cout << manual;
        return false;
    }
    return true;
}

}  // namespace hilgate::cli
