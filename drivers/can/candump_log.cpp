#include "drivers/can/candump_log.hpp"

#include <algorithm>

#include "drivers/can/error_frame.hpp"

namespace hilgate::can {

namespace {
constexpr char kHex[] = "0123456789ABCDEF";

int hex_value(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

std::optional<std::uint64_t> parse_digits(std::string_view s) {
    if (s.empty() || s.size() > 19) return std::nullopt;
    std::uint64_t v = 0;
    for (char c : s) {
        if (c < '0' || c > '9') return std::nullopt;
        v = v * 10 + static_cast<std::uint64_t>(c - '0');
    }
    return v;
}

// "(1436509052.249713)" -> ns; the fraction may have 1..9 digits.
std::optional<std::int64_t> parse_timestamp(std::string_view s) {
    if (s.size() < 4 || s.front() != '(' || s.back() != ')') return std::nullopt;
    s = s.substr(1, s.size() - 2);
    const auto dot = s.find('.');
    if (dot == std::string_view::npos) return std::nullopt;
    const auto frac_text = s.substr(dot + 1);
    const auto secs = parse_digits(s.substr(0, dot));
    const auto frac = parse_digits(frac_text);
    if (!secs || !frac || frac_text.size() > 9 || *secs > 9'000'000'000ull) return std::nullopt;
    std::int64_t ns = static_cast<std::int64_t>(*frac);
    for (std::size_t i = frac_text.size(); i < 9; ++i) ns *= 10;
    return static_cast<std::int64_t>(*secs) * 1'000'000'000 + ns;
}

// Hex byte pairs, optionally separated by '.', into frame.data; returns the byte count or -1.
int parse_data(std::string_view s, CanFrame& f, std::size_t max_len) {
    std::size_t n = 0;
    for (std::size_t i = 0; i < s.size();) {
        if (s[i] == '.') {
            ++i;
            continue;
        }
        if (i + 1 >= s.size() || n >= max_len) return -1;
        const int hi = hex_value(s[i]), lo = hex_value(s[i + 1]);
        if (hi < 0 || lo < 0) return -1;
        f.data[n++] = static_cast<std::uint8_t>(hi << 4 | lo);
        i += 2;
    }
    return static_cast<int>(n);
}

tl::expected<void, LogError> parse_id(std::string_view s, CanFrame& f) {
    if (s.size() != 3 && s.size() != 8) return tl::unexpected(LogError::bad_id);
    std::uint32_t v = 0;
    for (char c : s) {
        const int h = hex_value(c);
        if (h < 0) return tl::unexpected(LogError::bad_id);
        v = v << 4 | static_cast<std::uint32_t>(h);
    }
    if (s.size() == 3) {
        if (v > kStandardIdMask) return tl::unexpected(LogError::bad_id);
        f.id = v;
        return {};
    }
    f.error = (v & err::kFlag) != 0;
    f.extended = !f.error;
    if (!f.error && v > kExtendedIdMask) return tl::unexpected(LogError::bad_id);
    f.id = v & kExtendedIdMask;
    return {};
}

tl::expected<void, LogError> parse_payload(std::string_view s, CanFrame& f) {
    if (s.size() >= 2 && s[0] == '#') {  // CAN FD
        const int flags = hex_value(s[1]);
        if (flags < 0) return tl::unexpected(LogError::bad_flags);
        f.fd = true;
        f.fd_flags = static_cast<std::uint8_t>(flags);  // the whole nibble, as candump prints it
        const int n = parse_data(s.substr(2), f, kFdMaxLen);
        if (n < 0) return tl::unexpected(LogError::bad_data);
        if (!valid_fd_len(static_cast<std::uint8_t>(n))) return tl::unexpected(LogError::bad_length);
        f.len = static_cast<std::uint8_t>(n);
        return {};
    }
    if (!s.empty() && (s[0] == 'R' || s[0] == 'r')) {
        f.rtr = true;
        if (s.size() == 1) return {};
        const int len = hex_value(s[1]);
        if (s.size() != 2 || len < 0 || len > kClassicMaxLen) return tl::unexpected(LogError::bad_length);
        f.len = static_cast<std::uint8_t>(len);
        return {};
    }
    const auto dlc_suffix = s.find('_');  // "_<dlc>" for len8_dlc; the payload length is what matters here
    const int n = parse_data(s.substr(0, dlc_suffix), f, kClassicMaxLen);
    if (n < 0) return tl::unexpected(LogError::bad_data);
    f.len = static_cast<std::uint8_t>(n);
    return {};
}
}  // namespace

std::string_view to_string(LogError e) {
    switch (e) {
        case LogError::bad_timestamp:
            return "bad timestamp, expected (seconds.microseconds)";
        case LogError::bad_interface:
            return "missing interface name";
        case LogError::bad_id:
            return "bad identifier, expected 3 or 8 hex digits";
        case LogError::bad_data:
            return "bad data, expected hex byte pairs";
        case LogError::bad_length:
            return "bad length for the frame kind";
        case LogError::bad_flags:
            return "bad CAN FD flags nibble";
    }
    return "bad log line";
}

tl::expected<std::optional<LogRecord>, LogError> parse_log_line(std::string_view line) {
    while (!line.empty() && (line.back() == '\n' || line.back() == '\r' || line.back() == ' '))
        line.remove_suffix(1);
    if (line.empty() || line.front() != '(') return std::nullopt;
    const auto sp1 = line.find(' ');
    if (sp1 == std::string_view::npos) return tl::unexpected(LogError::bad_interface);
    const auto ts = parse_timestamp(line.substr(0, sp1));
    if (!ts) return tl::unexpected(LogError::bad_timestamp);
    const auto rest = line.substr(sp1 + 1);
    const auto sp2 = rest.find(' ');
    if (sp2 == 0 || sp2 == std::string_view::npos) return tl::unexpected(LogError::bad_interface);
    LogRecord r{CanFrame{}, rest.substr(0, sp2)};
    auto frame_text = rest.substr(sp2 + 1);
    if (const auto end = frame_text.find(' '); end != std::string_view::npos)
        frame_text = frame_text.substr(0, end);  // candump -L may append a direction/comment field
    const auto hash = frame_text.find('#');
    if (hash == std::string_view::npos) return tl::unexpected(LogError::bad_id);
    if (auto ok = parse_id(frame_text.substr(0, hash), r.frame); !ok) return tl::unexpected(ok.error());
    if (auto ok = parse_payload(frame_text.substr(hash + 1), r.frame); !ok) return tl::unexpected(ok.error());
    if (r.frame.error && (r.frame.fd || r.frame.rtr)) return tl::unexpected(LogError::bad_id);
    r.frame.timestamp_ns = *ts;
    return r;
}

namespace {
std::size_t put_hex(char* out, std::uint32_t v, int digits) {
    for (int i = digits - 1; i >= 0; --i, v >>= 4) out[i] = kHex[v & 0xF];
    return static_cast<std::size_t>(digits);
}
std::size_t put_frame(const CanFrame& f, char* out) {
    std::size_t n = 0;
    if (f.error)
        n += put_hex(out, (f.id & err::kClassMask) | err::kFlag, 8);
    else if (f.extended)
        n += put_hex(out, f.id & kExtendedIdMask, 8);
    else
        n += put_hex(out, f.id & kStandardIdMask, 3);
    out[n++] = '#';
    if (f.fd) {
        out[n++] = '#';
        out[n++] = kHex[f.fd_flags & 0xF];
    } else if (f.rtr) {
        out[n++] = 'R';
        if (f.len > 0 && f.len <= kClassicMaxLen) out[n++] = kHex[f.len];
        return n;
    }
    const std::size_t len = std::min<std::size_t>(f.len, f.fd ? kFdMaxLen : kClassicMaxLen);
    for (std::size_t i = 0; i < len; ++i) n += put_hex(out + n, f.data[i], 2);
    return n;
}
}  // namespace

std::string_view format_frame(const CanFrame& frame, LogLineBuffer& buffer) {
    return {buffer.data(), put_frame(frame, buffer.data())};
}

std::string_view format_log_line(const CanFrame& frame, std::string_view interface, LogLineBuffer& buffer) {
    char* out = buffer.data();
    const std::int64_t ts = std::max<std::int64_t>(frame.timestamp_ns, 0);
    std::uint64_t secs = static_cast<std::uint64_t>(ts / 1'000'000'000);
    const auto usec = static_cast<std::uint32_t>((ts % 1'000'000'000) / 1000);
    char digits[20];
    int nd = 0;
    do {
        digits[nd++] = static_cast<char>('0' + secs % 10);
        secs /= 10;
    } while (secs > 0);
    std::size_t n = 0;
    out[n++] = '(';
    for (int i = nd; i < 10; ++i) out[n++] = '0';  // candump pads seconds to 10 digits
    while (nd > 0) out[n++] = digits[--nd];
    out[n++] = '.';
    for (int i = 5, u = static_cast<int>(usec); i >= 0; --i, u /= 10)
        out[n + static_cast<std::size_t>(i)] = static_cast<char>('0' + u % 10);
    n += 6;
    out[n++] = ')';
    out[n++] = ' ';
    const std::size_t name_len = std::min<std::size_t>(interface.size(), 16);
    std::copy_n(interface.data(), name_len, out + n);
    n += name_len;
    out[n++] = ' ';
    n += put_frame(frame, out + n);
    return {buffer.data(), n};
}

}  // namespace hilgate::can
