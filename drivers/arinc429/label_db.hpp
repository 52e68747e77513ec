#pragma once
// The ARINC-429 label database: what each (equipment, label) carries and how it is scaled. Loaded from a TOML
// data file at run time; the built-in default is drivers/arinc429/labels.toml compiled in.
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <tl/expected.hpp>
#include <vector>

#include "drivers/arinc429/word.hpp"

namespace hilgate::a429 {

enum class Encoding : std::uint8_t { bnr, bcd, discrete };

// What an SSM code means for one label. The defaults depend on the encoding; vendors differ, so a label may
// override the table.
enum class SsmMeaning : std::uint8_t { failure_warning, no_computed_data, functional_test, normal, plus, minus };
using SsmTable = std::array<SsmMeaning, 4>;  // index = SSM code (bit31*2 + bit30)

std::string_view to_string(Encoding e);
std::string_view to_string(SsmMeaning m);
std::optional<SsmMeaning> parse_ssm_meaning(std::string_view text);
SsmTable default_ssm_table(Encoding e);
// True when the meaning says the data are usable (normal, or a BCD sign).
constexpr bool ssm_valid(SsmMeaning m) {
    return m == SsmMeaning::normal || m == SsmMeaning::plus || m == SsmMeaning::minus;
}

struct DiscreteField {
    std::string name;
    int lsb_bit = 11;  // ARINC bit numbers, inclusive
    int msb_bit = 11;
};

struct LabelDef {
    std::string equipment;  // e.g. "adc"; the key is (equipment, label) since meanings depend on the source
    std::uint8_t label = 0;
    std::string name;
    std::string unit;
    Encoding encoding = Encoding::bnr;
    // BNR: two's complement, sign in bit 29, field from bit 28 down over sig_bits; resolution = range / 2^sig_bits.
    double range = 0;
    int sig_bits = 0;
    // BCD: digit widths from bit 29 down, most significant first (DME 201: 3,4,4,4,4); value = digits * resolution.
    std::vector<int> digit_bits;
    double bcd_resolution = 0;
    std::vector<DiscreteField> fields;  // discrete words: named bit fields
    bool has_sdi = true;                // false when the data use bits 9-10 (20-bit BNR words)
    SsmTable ssm{};
    double min_interval_ms = 0;  // 0: no limit
    double max_interval_ms = 0;

    double resolution() const;
    int lsb_bit() const;  // ARINC bit of the least significant data bit
    double min_value() const;
    double max_value() const;
};

struct DbError {
    std::string source;  // file name or "<built-in>"
    int line = 0;
    std::string message;
    std::string what() const;  // "file:line: message"
};

class LabelDb {
public:
    // Parses the TOML text of a label file; `source` names it in error messages.
    static tl::expected<LabelDb, DbError> parse(std::string_view toml_text, std::string_view source);
    static tl::expected<LabelDb, DbError> load(const std::string& path);
    static const LabelDb& builtin();

    // The definition for (equipment, label); with no equipment, the first definition of that label in the file.
    const LabelDef* find(std::uint8_t label, std::string_view equipment = {}) const;
    const LabelDef* find(std::string_view name, std::string_view equipment = {}) const;
    const std::vector<LabelDef>& entries() const { return entries_; }
    std::vector<std::string> equipment() const;

    // A dense view of one equipment (or the default view) for the frame path: one indexed load per word.
    using View = std::array<const LabelDef*, 256>;
    View view(std::string_view equipment = {}) const;

    tl::expected<void, std::string> add(LabelDef def);

private:
    std::vector<LabelDef> entries_;
};

}  // namespace hilgate::a429
