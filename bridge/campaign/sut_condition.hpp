#pragma once
// What counts as the system under test reacting, read from one of its outputs that hilgate receives:
//   "ssm == failure_warning"   the ARINC-429 word's SSM means this (its label's SSM table), or "ssm != normal"
//   "bit 12 == 1"              a bit of the raw word: ARINC bit numbers 1..32 on ARINC-429, else bit 0 = LSB
//   "value > 0"                the decoded value in the parameter's SI unit (<, <=, >, >=, ==, !=)
// Parsed once from the campaign file (pure); evaluated per received sample.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <tl/expected.hpp>

#include "drivers/arinc429/label_db.hpp"

namespace hilgate::campaign {

struct SutCondition {
    enum class Kind : std::uint8_t { ssm, bit, value };
    enum class Op : std::uint8_t { eq, ne, lt, le, gt, ge };
    Kind kind = Kind::value;
    Op op = Op::gt;
    double number = 0;  // value: the threshold; bit: 0 or 1
    int bit = 0;        // as written: ARINC bit number on ARINC-429, else the raw bit from 0
    a429::SsmMeaning ssm = a429::SsmMeaning::failure_warning;
    std::string text;  // as written, for the evidence
};

tl::expected<SutCondition, std::string> parse_sut_condition(std::string_view text);

// One received sample: its value (SI), its raw word and, on ARINC-429, what its SSM means.
struct SutSample {
    double value = 0;
    std::uint32_t raw = 0;
    std::optional<a429::SsmMeaning> ssm;
};

// The value of an MQTT message from the SUT: a number, true / false (1 / 0), or a JSON object with a numeric
// "value" (hilgate's own payloads); nullopt for anything else.
std::optional<double> sut_message_value(std::string_view payload);

// `raw_bit`: the raw bit the condition's bit is (ARINC bit N is raw bit N - 1); unused by other kinds.
bool holds(const SutCondition& c, const SutSample& s, int raw_bit);

}  // namespace hilgate::campaign
