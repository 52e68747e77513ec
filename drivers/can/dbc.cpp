#include "drivers/can/dbc.hpp"

#include <cctype>
#include <charconv>
#include <fstream>
#include <sstream>

namespace hilgate::can {

namespace {
// A cursor over one statement; every read skips leading blanks.
struct Cursor {
    std::string_view s;
    std::size_t i = 0;
    void skip() {
        while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\r')) ++i;
    }
    bool done() {
        skip();
        return i >= s.size();
    }
    bool eat(char c) {
        skip();
        if (i < s.size() && s[i] == c) return ++i, true;
        return false;
    }
    std::string_view word() {  // identifier: letters, digits, '_'
        skip();
        const std::size_t b = i;
        while (i < s.size() && (std::isalnum(static_cast<unsigned char>(s[i])) || s[i] == '_')) ++i;
        return s.substr(b, i - b);
    }
    std::string_view number_text() {
        skip();
        const std::size_t b = i;
        while (i < s.size() && (std::isdigit(static_cast<unsigned char>(s[i])) || s[i] == '-' ||
                                s[i] == '+' || s[i] == '.' || s[i] == 'e' || s[i] == 'E'))
            ++i;
        return s.substr(b, i - b);
    }
    template <typename T>
    bool number(T& out) {
        const auto t = number_text();
        if (t.empty()) return false;
        const char* first = t.data();
        if constexpr (std::is_integral_v<T>)
            if (*first == '+') ++first;
        const auto [p, ec] = std::from_chars(first, t.data() + t.size(), out);
        return ec == std::errc{} && p == t.data() + t.size();
    }
    bool quoted(std::string& out) {
        if (!eat('"')) return false;
        out.clear();
        while (i < s.size() && s[i] != '"') {
            if (s[i] == '\\' && i + 1 < s.size()) ++i;
            out.push_back(s[i++]);
        }
        return eat('"');
    }
};

using Result = tl::expected<void, std::string>;
tl::unexpected<std::string> fail(std::string m) {
    return tl::unexpected(std::move(m));
}

Result parse_message(Cursor& c, SignalMap& map) {
    std::uint64_t id = 0;
    if (!c.number(id) || id > 0xFFFFFFFFull) return fail("BO_: expected a decimal message id");
    MessageDef m;
    m.extended = (id & 0x80000000ull) != 0;
    m.id = static_cast<std::uint32_t>(id & (m.extended ? kExtendedIdMask : 0xFFFFFFFFu));
    if (!m.extended && m.id > kStandardIdMask)
        return fail("BO_: 11-bit id above 0x7FF (set bit 31 for 29-bit ids)");
    m.name = std::string(c.word());
    if (m.name.empty() || !c.eat(':')) return fail("BO_: expected 'name:' after the id");
    unsigned len = 0;
    if (!c.number(len) || len > kFdMaxLen) return fail("BO_: expected a length of 0..64 bytes");
    m.length = static_cast<std::uint8_t>(len);
    m.transmitter = std::string(c.word());
    if (m.name == "VECTOR__INDEPENDENT_SIG_MSG") return {};  // holds unplaced signals, not a real message
    if (map.find(m.id, m.extended)) return fail("BO_: duplicate message id " + std::to_string(m.id));
    map.messages.push_back(std::move(m));
    return {};
}

Result parse_mux(std::string_view tag, Signal& s) {
    if (tag == "M") {
        s.mux = MuxRole::multiplexor;
        return {};
    }
    if (tag.size() < 2 || tag[0] != 'm') return fail("SG_: bad multiplexer tag '" + std::string(tag) + "'");
    if (tag.back() == 'M') return fail("SG_: extended multiplexing (m<n>M) is not supported");
    const auto [p, ec] = std::from_chars(tag.data() + 1, tag.data() + tag.size(), s.mux_value);
    if (ec != std::errc{} || p != tag.data() + tag.size()) return fail("SG_: bad multiplexer tag");
    s.mux = MuxRole::multiplexed;
    return {};
}

Result parse_layout(Cursor& c, Signal& s) {
    unsigned start = 0, length = 0, order = 0;
    if (!c.number(start) || !c.eat('|') || !c.number(length) || !c.eat('@'))
        return fail("SG_: expected start|length@");
    const auto t = c.number_text();  // "1+" is read as "1+": split by hand
    if (t.size() != 2 || (t[0] != '0' && t[0] != '1') || (t[1] != '+' && t[1] != '-')) {
        if (t.size() != 1 || !c.eat('-')) return fail("SG_: expected @0/@1 followed by + or -");
        s.is_signed = true;
    } else {
        s.is_signed = t[1] == '-';
    }
    order = static_cast<unsigned>(t[0] - '0');
    if (length < 1 || length > 64 || start > 511)
        return fail("SG_: length must be 1..64 and start bit 0..511");
    s.start_bit = static_cast<std::uint16_t>(start);
    s.length = static_cast<std::uint16_t>(length);
    s.order = order == 1 ? ByteOrder::intel : ByteOrder::motorola;
    if (!c.eat('(') || !c.number(s.scale) || !c.eat(',') || !c.number(s.offset) || !c.eat(')'))
        return fail("SG_: expected (scale,offset)");
    if (!c.eat('[') || !c.number(s.minimum) || !c.eat('|') || !c.number(s.maximum) || !c.eat(']'))
        return fail("SG_: expected [minimum|maximum]");
    if (!c.quoted(s.unit)) return fail("SG_: expected a quoted unit");
    return {};
}

Result parse_signal(Cursor& c, SignalMap& map) {
    if (map.messages.empty()) return fail("SG_ outside a BO_ message");
    MessageDef& m = map.messages.back();
    Signal s;
    s.name = std::string(c.word());
    if (s.name.empty()) return fail("SG_: expected a signal name");
    if (!c.eat(':')) {
        if (auto ok = parse_mux(c.word(), s); !ok) return ok;
        if (!c.eat(':')) return fail("SG_: expected ':' after the signal name");
    }
    if (auto ok = parse_layout(c, s); !ok) return ok;
    if (bytes_needed(s) > m.length)
        return fail("SG_ " + s.name + ": does not fit in the message's " + std::to_string(m.length) +
                    " bytes");
    if (s.mux == MuxRole::multiplexor) {
        if (m.multiplexor >= 0) return fail("SG_ " + s.name + ": a second multiplexor in one message");
        m.multiplexor = static_cast<int>(m.signals.size());
    }
    m.signals.push_back(std::move(s));
    return {};
}

Result parse_value_names(Cursor& c, SignalMap& map) {
    std::uint64_t id = 0;
    if (!c.number(id)) return {};  // "VAL_ <env var> ..." names environment variables: not ours
    const bool extended = (id & 0x80000000ull) != 0;
    MessageDef* m =
        map.find(static_cast<std::uint32_t>(id & (extended ? kExtendedIdMask : 0xFFFFFFFFu)), extended);
    if (!m) return fail("VAL_: no message with id " + std::to_string(id));
    const auto name = c.word();
    Signal* sig = nullptr;
    for (auto& s : m->signals)
        if (s.name == name) sig = &s;
    if (!sig) return fail("VAL_: message " + m->name + " has no signal " + std::string(name));
    while (!c.eat(';')) {
        ValueName v;
        if (!c.number(v.raw) || !c.quoted(v.name))
            return fail("VAL_: expected <value> \"<name>\" pairs ending in ';'");
        sig->value_names.push_back(std::move(v));
    }
    return {};
}

// Quotes that are not escaped; an odd count means the statement continues on the next line.
bool opens_string(std::string_view line) {
    bool open = false;
    for (std::size_t i = 0; i < line.size(); ++i) {
        if (line[i] == '\\' && open)
            ++i;
        else if (line[i] == '"')
            open = !open;
    }
    return open;
}
}  // namespace

tl::expected<SignalMap, DbcError> parse_dbc(std::string_view text) {
    SignalMap map;
    std::size_t line_no = 0;
    bool in_string = false;  // inside a multi-line quoted string of a skipped statement
    while (!text.empty()) {
        const auto nl = text.find('\n');
        const auto line = text.substr(0, nl);
        text = nl == std::string_view::npos ? std::string_view{} : text.substr(nl + 1);
        ++line_no;
        if (in_string) {
            in_string = opens_string(line) ? false : true;
            continue;
        }
        Cursor c{line};
        const auto keyword = c.word();
        Result r;
        if (keyword == "BO_")
            r = parse_message(c, map);
        else if (keyword == "SG_")
            r = parse_signal(c, map);
        else if (keyword == "VAL_")
            r = parse_value_names(c, map);
        else
            in_string = opens_string(line);
        if (!r) return tl::unexpected(DbcError{line_no, std::move(r.error())});
    }
    return map;
}

tl::expected<SignalMap, DbcError> read_dbc(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return tl::unexpected(DbcError{0, "cannot open DBC file"});
    std::stringstream text;
    text << in.rdbuf();
    return parse_dbc(text.str());
}

tl::expected<SignalMap, std::string> load_dbc(const std::string& path) {
    auto map = read_dbc(path);
    if (!map)
        return tl::unexpected(path + ":" + std::to_string(map.error().line) + ": " + map.error().message);
    return std::move(*map);
}

}  // namespace hilgate::can
