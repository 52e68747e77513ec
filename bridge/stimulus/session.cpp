#include "bridge/stimulus/session.hpp"

#include <cmath>

namespace hilgate::stimulus {

std::string_view to_string(ErrorKind k) {
    switch (k) {
        case ErrorKind::link: return "link";
        case ErrorKind::no_answer: return "no answer";
        case ErrorKind::garbage: return "garbage";
        case ErrorKind::device_error: return "device error";
        case ErrorKind::mismatch: return "read-back mismatch";
    }
    return "?";
}

StreamLink::StreamLink(std::unique_ptr<serial::ByteStream> stream, Terminator terminator)
    : stream_(std::move(stream)), terminator_(terminator_text(terminator)) {}

Result<void> StreamLink::send(std::string_view line) {
    std::string out(line);
    out += terminator_;
    const auto bytes = std::as_bytes(std::span(out.data(), out.size()));
    const auto written = stream_->write_all(bytes, serial::Clock::now() + std::chrono::seconds(2));
    if (!written) return tl::unexpected(Error{ErrorKind::link, written.error().message});
    if (*written != bytes.size())
        return tl::unexpected(Error{ErrorKind::link, std::string(stream_->path()) + ": write timed out"});
    return {};
}

Result<std::string> StreamLink::receive(std::chrono::milliseconds timeout) {
    const auto deadline = serial::Clock::now() + timeout;
    while (true) {
        if (const auto end = pending_.find_first_of("\r\n"); end != std::string::npos) {
            std::string line = pending_.substr(0, end);
            std::size_t skip = end + 1;
            if (pending_[end] == '\r' && skip < pending_.size() && pending_[skip] == '\n') ++skip;
            pending_.erase(0, skip);
            if (line.empty()) continue;  // the LF of a CRLF that arrived in a later read
            return line;
        }
        if (pending_.size() > 4096)
            return tl::unexpected(Error{ErrorKind::garbage, "a reply of more than 4096 bytes without a terminator"});
        std::byte buffer[512];
        const auto n = stream_->read_for(buffer, deadline);
        if (!n) return tl::unexpected(Error{ErrorKind::link, n.error().message});
        if (*n == 0) return tl::unexpected(Error{ErrorKind::no_answer, "no reply within " +
                                                                           std::to_string(timeout.count()) + " ms"});
        pending_.append(reinterpret_cast<const char*>(buffer), *n);
    }
}

Session::Session(const Profile& profile, LineLink& link, TrafficLog log)
    : profile_(&profile), link_(&link), log_(std::move(log)), timeout_(profile.timeout_ms) {}

Result<void> Session::send(std::string_view command) {
    if (log_) log_(TrafficKind::command, command);
    ++commands_;
    return link_->send(command);
}

Result<std::string> Session::query(std::string_view command) {
    if (auto sent = send(command); !sent) return tl::unexpected(sent.error());
    ++queries_;
    auto reply = link_->receive(timeout_);
    if (!reply) {
        reply.error().message = std::string(command) + ": " + reply.error().message;
        return reply;
    }
    if (log_) log_(TrafficKind::reply, *reply);
    return reply;
}

Result<double> Session::query_number(std::string_view command) {
    auto reply = query(command);
    if (!reply) return tl::unexpected(reply.error());
    const auto r = parse_reply(*reply, profile_->echo_header, command);
    if (!r) return tl::unexpected(Error{ErrorKind::garbage, std::string(command) + " answered '" + *reply + "'"});
    return r->value;
}

Result<void> Session::check_errors(std::string_view after) {
    if (profile_->error_query.empty()) return {};
    auto reply = query(profile_->error_query);
    if (!reply) return tl::unexpected(reply.error());
    const auto code = parse_error_code(*reply);
    if (!code)
        return tl::unexpected(
            Error{ErrorKind::garbage, profile_->error_query + " answered '" + *reply + "' (not an error code)"});
    if (*code == 0) return {};
    // Drain the rest of the queue so the next command's check is its own (a queue holds a few entries).
    std::string all = *reply;
    for (int i = 0; i < 8; ++i) {
        auto more = query(profile_->error_query);
        if (!more || parse_error_code(*more).value_or(0) == 0) break;
        all += "; " + *more;
    }
    if (log_) log_(TrafficKind::error, all);
    return tl::unexpected(Error{ErrorKind::device_error, std::string(after) + ": " + all});
}

Result<void> Session::verify(std::string_view query_text, double expected, double resolution, std::string_view what) {
    auto v = query_number(query_text);
    if (!v) return tl::unexpected(v.error());
    // What was sent was rounded to the device's resolution: it reads back within half of it.
    if (std::abs(*v - expected) > 0.5 * resolution + 1e-9 * std::abs(expected))
        return tl::unexpected(Error{ErrorKind::mismatch, std::string(what) + " read back " + std::to_string(*v) +
                                                             ", sent " + std::to_string(expected)});
    return {};
}

Result<std::string> Session::start(const std::vector<double>& rates) {
    std::string identity;
    if (!profile_->identify.empty()) {
        auto id = query(profile_->identify);
        if (!id) return tl::unexpected(id.error());
        identity = *id;
    }
    for (const auto& c : profile_->init)
        if (auto ok = send(c); !ok) return tl::unexpected(ok.error());
    if (auto ok = check_errors("init"); !ok) return tl::unexpected(ok.error());
    for (std::size_t i = 0; i < profile_->quantities.size() && i < rates.size(); ++i) {
        const auto& q = profile_->quantities[i];
        if (q.rate.empty() || rates[i] <= 0) continue;
        if (auto ok = send(fill(q.rate, rates[i])); !ok) return tl::unexpected(ok.error());
        if (auto ok = check_errors(q.name + " rate"); !ok) return tl::unexpected(ok.error());
        if (!q.rate_query.empty())
            if (auto ok = verify(q.rate_query, rates[i], q.resolution, q.name + " rate"); !ok)
                return tl::unexpected(ok.error());
    }
    if (auto ok = send(profile_->control); !ok) return tl::unexpected(ok.error());
    if (auto ok = check_errors("control mode"); !ok) return tl::unexpected(ok.error());
    return identity;
}

Result<void> Session::command(std::size_t quantity, double value, bool check) {
    const auto& q = profile_->quantities.at(quantity);
    const double sent = std::round(value / q.resolution) * q.resolution;
    const std::string text = fill(q.set, sent);
    if (auto ok = send(text); !ok || !check) return ok;
    if (auto ok = check_errors(text); !ok) return ok;
    if (!q.set_query.empty()) return verify(q.set_query, sent, q.resolution, q.name + " set-point");
    return {};
}

Result<Measured> Session::measure(std::size_t quantity) {
    const auto& q = profile_->quantities.at(quantity);
    auto reply = query(q.measure);
    if (!reply) return tl::unexpected(reply.error());
    const auto r = parse_reply(*reply, profile_->echo_header, q.measure);
    if (!r || (q.measure_flag && !r->flag))
        return tl::unexpected(Error{ErrorKind::garbage, q.measure + " answered '" + *reply + "'"});
    Measured m{r->value, std::nullopt};
    if (q.measure_flag) m.in_limits = *r->flag != 0;
    return m;
}

Result<std::uint32_t> Session::status() {
    auto v = query_number(profile_->status_query);
    if (!v) return tl::unexpected(v.error());
    if (*v < 0 || *v > 4294967295.0 || *v != std::floor(*v))
        return tl::unexpected(Error{ErrorKind::garbage, profile_->status_query + " answered " + std::to_string(*v)});
    return static_cast<std::uint32_t>(*v);
}

Result<bool> Session::safe() {
    for (const auto& c : profile_->safe)
        if (auto ok = send(c); !ok) return tl::unexpected(ok.error());
    if (profile_->safe_query.empty()) return false;
    auto reply = query(profile_->safe_query);
    if (!reply) return tl::unexpected(reply.error());
    const auto got = parse_reply(*reply, profile_->echo_header, profile_->safe_query);
    const auto want = parse_reply(profile_->safe_reply, false);
    return got && want && got->value == want->value;
}

}  // namespace hilgate::stimulus
