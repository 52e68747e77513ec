#pragma once
// The transmit list of an emulated ARINC-429 converter (`hilgate emulate a429 --schedule FILE`): which labels
// go out, how often, with which SDI/SSM/channel, and where the value comes from. Parsed from TOML once, then
// run by ScheduleRunner on a clock the caller owns (virtual time in tests).
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <tl/expected.hpp>
#include <vector>

#include "drivers/arinc429/framer.hpp"
#include "drivers/arinc429/label_db.hpp"

namespace hilgate::a429 {

enum class SourceKind : std::uint8_t { constant, ramp, sine };

struct ValueSource {
    SourceKind kind = SourceKind::constant;
    double value = 0;         // constant
    double from = 0, to = 0;  // ramp: sawtooth from -> to over period_s, then again from `from`
    double offset = 0, amplitude = 0, phase_deg = 0;  // sine
    double period_s = 1;                              // ramp and sine

    double at(double t_s) const;
    double lowest() const;
    double highest() const;
};

struct ScheduledWord {
    const LabelDef* def = nullptr;  // points into the LabelDb the schedule was parsed against
    unsigned sdi = 0;
    std::optional<unsigned> ssm;  // empty: the encoding's "valid" code
    std::uint8_t channel = 0;
    double rate_hz = 0;
    ValueSource source;
    unsigned bad_parity_every = 0;  // fault injection: every Nth word goes out with its parity bit flipped
    int line = 0;                   // where it was defined, for messages
};

struct Schedule {
    std::vector<ScheduledWord> words;
};

// Errors are "file:line: message". `db` must outlive the schedule.
tl::expected<Schedule, std::string> parse_schedule(std::string_view toml_text, std::string_view source,
                                                   const LabelDb& db);
tl::expected<Schedule, std::string> load_schedule(const std::string& path, const LabelDb& db);

struct RunnerCounters {
    std::uint64_t words = 0;
    std::uint64_t encode_errors = 0;  // a value the label could not carry at run time (never silent)
    std::uint64_t bad_parity = 0;     // words sent with parity flipped on purpose
};

// Emits every word due up to `now_s` (seconds since start), in time order, each stamped with its due time.
class ScheduleRunner {
  public:
    explicit ScheduleRunner(const Schedule& schedule);
    double next_due_s() const;
    template <class Emit>
    void run_until(double now_s, Emit&& emit) {
        for (;;) {
            const std::size_t i = earliest();
            if (i == kNone || next_s_[i] > now_s) return;
            if (auto w = make(i)) emit(*w);
            next_s_[i] = static_cast<double>(++sent_[i]) / schedule_.words[i].rate_hz;
        }
    }
    const RunnerCounters& counters() const { return counters_; }

  private:
    static constexpr std::size_t kNone = static_cast<std::size_t>(-1);
    std::size_t earliest() const;
    std::optional<ReceivedWord> make(std::size_t i);

    const Schedule& schedule_;
    std::vector<double> next_s_;
    std::vector<std::uint64_t> sent_;
    RunnerCounters counters_;
};

}  // namespace hilgate::a429
