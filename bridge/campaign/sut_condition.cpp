#include "bridge/campaign/sut_condition.hpp"

#include <array>
#include <nlohmann/json.hpp>
#include <utility>

#include "drivers/number_text.hpp"

namespace hilgate::campaign {

namespace {

using Op = SutCondition::Op;

// The longest first, so "<=" is not read as "<".
constexpr std::array<std::pair<std::string_view, Op>, 6> kOps{{
    {"==", Op::eq}, {"!=", Op::ne}, {"<=", Op::le}, {">=", Op::ge}, {"<", Op::lt}, {">", Op::gt}}};

const char* const kForms = "\"ssm == failure_warning\", \"bit 12 == 1\" or \"value > 0\"";

template <class T>
bool compare(Op op, T a, T b) {
    switch (op) {
        case Op::eq: return a == b;
        case Op::ne: return a != b;
        case Op::lt: return a < b;
        case Op::le: return a <= b;
        case Op::gt: return a > b;
        case Op::ge: return a >= b;
    }
    return false;
}

}  // namespace

tl::expected<SutCondition, std::string> parse_sut_condition(std::string_view text) {
    SutCondition c;
    c.text = std::string(text::trim(text));
    std::string_view rest = c.text;
    std::size_t at = std::string_view::npos, width = 0;
    for (const auto& [symbol, op] : kOps)
        if (const auto p = rest.find(symbol); p != std::string_view::npos && p < at) at = p, width = symbol.size(), c.op = op;
    if (at == std::string_view::npos) return tl::unexpected(std::string("a condition is ") + kForms);
    const std::string_view lhs = text::trim(rest.substr(0, at)), rhs = text::trim(rest.substr(at + width));
    const bool equality = c.op == Op::eq || c.op == Op::ne;
    if (lhs == "ssm") {
        c.kind = SutCondition::Kind::ssm;
        const auto meaning = a429::parse_ssm_meaning(rhs);
        if (!meaning)
            return tl::unexpected("'" + std::string(rhs) +
                                  "' is no SSM meaning: failure_warning, no_computed_data (ncd), functional_test, "
                                  "normal, plus, minus");
        if (!equality) return tl::unexpected(std::string("an SSM is compared with == or !="));
        c.ssm = *meaning;
        return c;
    }
    if (lhs.starts_with("bit")) {
        c.kind = SutCondition::Kind::bit;
        const auto n = text::number(lhs.substr(3));
        if (!n || *n != static_cast<int>(*n) || *n < 0 || *n > 32)
            return tl::unexpected("'" + std::string(lhs) + "': bit N, N a bit number 0..32");
        c.bit = static_cast<int>(*n);
        const auto v = text::number(rhs);
        if (!equality || !v || (*v != 0 && *v != 1)) return tl::unexpected(std::string("a bit is == 0, == 1, != 0 or != 1"));
        c.number = *v;
        return c;
    }
    if (lhs == "value") {
        c.kind = SutCondition::Kind::value;
        const auto v = text::number(rhs);
        if (!v) return tl::unexpected("'" + std::string(rhs) + "' is no number");
        c.number = *v;
        return c;
    }
    return tl::unexpected("'" + std::string(lhs) + "': a condition is " + kForms);
}

std::optional<double> sut_message_value(std::string_view payload) {
    if (auto v = text::number(payload)) return v;
    const auto j = nlohmann::json::parse(payload, nullptr, false);
    if (j.is_boolean()) return j.get<bool>() ? 1.0 : 0.0;
    if (j.is_object() && j.contains("value") && j["value"].is_number()) return j["value"].get<double>();
    return std::nullopt;
}

bool holds(const SutCondition& c, const SutSample& s, int raw_bit) {
    switch (c.kind) {
        case SutCondition::Kind::ssm:
            return s.ssm && compare(c.op, *s.ssm, c.ssm);
        case SutCondition::Kind::bit:
            return raw_bit >= 0 && raw_bit < 32 && compare(c.op, (s.raw >> raw_bit) & 1u, static_cast<std::uint32_t>(c.number));
        case SutCondition::Kind::value:
            return compare(c.op, s.value, c.number);
    }
    return false;
}

}  // namespace hilgate::campaign
