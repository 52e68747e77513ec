// The web console's pure parts: the listen address, the Host / Origin / token rules, the stream's
// decimation, its history ring with per-client cursors and its edge log; and the edge log's limit counted
// through a running console.
#include <doctest/doctest.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <thread>

#include "bridge/web/stream_history.hpp"
#include "bridge/web/web_access.hpp"
#include "bridge/web/web_console.hpp"
#include "bridge/web/web_feed.hpp"

using namespace hilgate::web;

TEST_CASE("web: [ADDR:]PORT") {
    auto a = parse_listen_address("8080");
    REQUIRE(a);
    CHECK(a->host == "127.0.0.1");
    CHECK(a->port == 8080);
    a = parse_listen_address("0.0.0.0:9000");
    REQUIRE(a);
    CHECK(a->host == "0.0.0.0");
    CHECK(a->port == 9000);
    a = parse_listen_address("localhost:0");
    REQUIRE(a);
    CHECK(a->host == "127.0.0.1");
    CHECK(a->port == 0);
    CHECK_FALSE(parse_listen_address(""));
    CHECK_FALSE(parse_listen_address("80800"));
    CHECK_FALSE(parse_listen_address("bench.local:8080"));
    CHECK_FALSE(parse_listen_address("1.2.3:8080"));
    CHECK_FALSE(parse_listen_address("1.2.3.256:8080"));
    CHECK_FALSE(parse_listen_address("127.0.0.1:"));
    CHECK_FALSE(parse_listen_address("127.0.0.1:-1"));
    CHECK(is_loopback("127.0.0.1"));
    CHECK(is_loopback("127.1.2.3"));
    CHECK_FALSE(is_loopback("10.0.0.1"));
    CHECK_FALSE(is_loopback("0.0.0.0"));
}

TEST_CASE("web: Host and Origin must name the console (DNS rebinding)") {
    const ListenAddress loop{"127.0.0.1", 8080};
    CHECK(host_allowed("127.0.0.1:8080", loop));
    CHECK(host_allowed("localhost:8080", loop));
    CHECK_FALSE(host_allowed("127.0.0.1:8081", loop));
    CHECK_FALSE(host_allowed("127.0.0.1", loop));
    CHECK_FALSE(host_allowed("evil.example:8080", loop));  // a rebound name resolving to 127.0.0.1
    CHECK_FALSE(host_allowed("10.0.0.5:8080", loop));
    CHECK_FALSE(host_allowed("", loop));
    CHECK(origin_allowed("http://127.0.0.1:8080", loop));
    CHECK(origin_allowed("http://localhost:8080", loop));
    CHECK_FALSE(origin_allowed("http://evil.example:8080", loop));
    CHECK_FALSE(origin_allowed("https://127.0.0.1:8080", loop));
    CHECK_FALSE(origin_allowed("null", loop));
    CHECK_FALSE(origin_allowed("http://127.0.0.1:8080.evil.example", loop));
    const ListenAddress one{"10.0.0.5", 80};
    CHECK(host_allowed("10.0.0.5:80", one));
    CHECK_FALSE(host_allowed("localhost:80", one));
    CHECK_FALSE(host_allowed("10.0.0.6:80", one));
    const ListenAddress any{"0.0.0.0", 80};
    CHECK(host_allowed("10.0.0.6:80", any));
    CHECK_FALSE(host_allowed("bench.local:80", any));
}

TEST_CASE("web: the bearer token") {
    const std::string token = "0123456789abcdef0123456789abcdef";
    CHECK(bearer_matches("Bearer " + token, token));
    CHECK_FALSE(bearer_matches("Bearer " + token.substr(1), token));
    CHECK_FALSE(bearer_matches("Bearer " + token + "x", token));
    CHECK_FALSE(bearer_matches("bearer " + token, token));
    CHECK_FALSE(bearer_matches(token, token));
    CHECK_FALSE(bearer_matches("Bearer ", ""));
    const auto a = random_token(), b = random_token();
    CHECK(a.size() == 32);
    CHECK(a != b);
    auto t = choose_token({"127.0.0.1", 1}, "", "");
    REQUIRE(t);
    CHECK(t->size() == 32);
    t = choose_token({"0.0.0.0", 1}, "", "");
    REQUIRE_FALSE(t);
    CHECK(t.error().find("token") != std::string::npos);
    ::setenv("HILGATE_WEB_TEST_TOKEN", "short", 1);
    CHECK_FALSE(choose_token({"0.0.0.0", 1}, "", "HILGATE_WEB_TEST_TOKEN"));
    ::setenv("HILGATE_WEB_TEST_TOKEN", "a-token-of-my-own-1234", 1);
    t = choose_token({"0.0.0.0", 1}, "", "HILGATE_WEB_TEST_TOKEN");
    REQUIRE(t);
    CHECK(*t == "a-token-of-my-own-1234");
    CHECK_FALSE(choose_token({"0.0.0.0", 1}, "/nonexistent/token", ""));
}

TEST_CASE("web: decimation keeps the latest values and the worst health between frames") {
    StreamDecimator d(2);
    std::string out;
    d.frame_json(out);
    CHECK(out == R"({"t":0,"p":[null,null]})");
    SampleSlot s;
    s.parameter = 1;
    s.t_s = 1.0, s.measured = 10, s.reference = 11, s.sigma = 0.5, s.residual = -1, s.ratio = 0.25;
    d.absorb(s);
    s.t_s = 1.1, s.health = 1, s.reasons = 1;  // a SUSPECT sample between two frames
    d.absorb(s);
    s.t_s = 1.2, s.health = 0, s.reasons = 0, s.measured = 12, s.residual = std::nan("");
    d.absorb(s);
    d.frame_json(out);
    auto j = nlohmann::json::parse(out);
    CHECK(j["t"] == doctest::Approx(1.2));
    CHECK(j["p"][0].is_null());
    CHECK(j["p"][1][0] == 12);
    CHECK(j["p"][1][3].is_null());  // NaN residual
    CHECK(j["p"][1][5] == 1);       // the worst since the last frame
    CHECK(j["p"][1][6] == 0);       // the latest reasons
    d.frame_json(out);
    j = nlohmann::json::parse(out);
    CHECK(j["p"][1][5] == 0);  // reset to the latest after a frame
    CHECK(d.absorbed() == 3);
    s.parameter = 7;  // not a parameter of this bench: ignored
    d.absorb(s);
    CHECK(d.absorbed() == 3);
}

TEST_CASE("web: latitude and longitude frames carry their metres per degree (ctl's status table's metres)") {
    StreamDecimator d(std::vector<std::string>{"gnss.latitude_deg", "gnss.longitude_deg", "adc.tas_mps",
                                               "ins.longitude_deg"});
    SampleSlot s;
    s.parameter = 1, s.t_s = 1.0, s.measured = 8.0001, s.reference = 8.0, s.residual = 1e-4, s.sigma = 2e-5;
    d.absorb(s);  // a longitude before its latitude: no scale yet
    std::string out;
    d.frame_json(out);
    auto j = nlohmann::json::parse(out);
    REQUIRE(j["p"][1].size() == 8);
    CHECK(j["p"][1][7].is_null());
    s.parameter = 0, s.measured = 45.0001234, s.reference = 45.0, s.residual = 1e-4;
    d.absorb(s);
    s.parameter = 2, s.measured = 50, s.reference = 50, s.ratio = 0.123456789;
    d.absorb(s);
    s.parameter = 3, s.measured = 8.0, s.reference = 8.0;
    d.absorb(s);
    d.frame_json(out);
    j = nlohmann::json::parse(out);
    // WGS-84 at 45 degrees (published degree lengths): 111,132.0 m of latitude, 78,846.8 m of longitude.
    CHECK(j["p"][0][7].get<double>() == doctest::Approx(111132.0).epsilon(1e-5));
    CHECK(j["p"][1][7].get<double>() == doctest::Approx(78846.8).epsilon(1e-5));
    CHECK(j["p"][2].size() == 7);  // not a position
    // Digits: a position's value to 9 (1e-6 degrees, as the table shows it), a ratio to 5.
    CHECK(j["p"][0][0].get<double>() == doctest::Approx(45.0001234).epsilon(1e-10));
    CHECK(j["p"][2][4].get<double>() == 0.12346);
    CHECK(j["p"][3][7].is_null());  // ins has no latitude parameter on this bench
}

TEST_CASE("web: the history ring with a cursor per client") {
    StreamHistory h(4);
    std::uint64_t skipped = 0;
    CHECK(h.first() == 0);
    CHECK(h.next() == 0);
    for (int i = 0; i < 6; ++i) h.push("f" + std::to_string(i));
    CHECK(h.first() == 2);
    CHECK(h.next() == 6);
    CHECK(h.at(2) == "f2");
    CHECK(h.at(5) == "f5");
    // A late joiner starts at the oldest frame kept, and nothing counts as skipped.
    CHECK(h.resume(0, false, 2, skipped) == 2);
    CHECK(skipped == 0);
    // A live client inside its lag reads on.
    CHECK(h.resume(4, true, 2, skipped) == 4);
    CHECK(skipped == 0);
    // A live client further behind than the lag jumps to the newest; what it missed is counted.
    CHECK(h.resume(3, true, 2, skipped) == 5);
    CHECK(skipped == 2);
    // A live client overwritten: from the oldest kept, then to the newest.
    skipped = 0;
    CHECK(h.resume(0, true, 10, skipped) == 2);
    CHECK(skipped == 2);
}

TEST_CASE("web: the edge log keeps its limit and counts the edges after it") {
    EdgeLog log(4096);
    for (int i = 0; i < 4096 + 7; ++i) log.add("e" + std::to_string(i));
    CHECK(log.size() == 4096);
    CHECK(log.at(4095) == "e4095");
    CHECK(log.not_kept() == 7);
}

TEST_CASE("web: a running console counts the edges past 4,096 in the web observer's status (ctl status)") {
    hilgate::config::WebConfig web;
    web.port = 0;
    WebConsole console(web, {"127.0.0.1", 0}, std::string(32, 'a'), "{}", {"adc.tas_mps"}, ConsoleLinks{});
    console.start();
    auto* feed = console.feed();
    // In batches the edge ring (1,024) holds, each drained by the console before the next.
    const int batch = 1000, batches = 5;
    for (int b = 0; b < batches; ++b) {
        for (int i = 0; i < batch; ++i) feed->on_fault("bias adc.tas_mps", "adc.tas_mps", i % 2 == 0, b * batch + i);
        const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(30);  // a guard, not a measure
        while (console.counters().edges + console.counters().edges_not_kept < std::uint64_t(b + 1) * batch &&
               std::chrono::steady_clock::now() < until)
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    const auto c = console.counters();
    CHECK(c.dropped == 0);
    CHECK(c.edges == 4096);
    CHECK(c.edges_not_kept == batch * batches - 4096);
    hilgate::engine::ObserverStatus status;
    REQUIRE(feed->status(status));
    CHECK(status.name == "web");
    const auto counter = [&](std::string_view name) {
        for (const auto& [n, v] : status.counters)
            if (n == name) return v;
        return ~std::uint64_t{0};
    };
    CHECK(counter("edges_not_kept") == batch * batches - 4096);
    CHECK(counter("dropped") == 0);
}

TEST_CASE("web: the feed copies into its rings and counts what they refuse") {
    WebFeed feed;
    hilgate::engine::SampleRecord r{};
    r.parameter = 3;
    r.measured = 1.5;
    r.health = hilgate::validate::Health::failed;
    for (int i = 0; i < (1 << 14) + 5; ++i) feed.on_sample(r);
    CHECK(feed.dropped() == 5);
    std::size_t n = 0;
    feed.drain_samples([&](const SampleSlot& s) {
        n += s.parameter == 3 && s.measured == 1.5 && s.health == 2;
    });
    CHECK(n == (1 << 14));
    feed.on_fault("a name longer than the forty-eight characters a slot keeps, cut", "adc.tas_mps", true, 4.0);
    feed.on_health({2, {5.0, hilgate::validate::Health::ok, hilgate::validate::Health::failed, 1}});
    std::vector<std::string> edges;
    feed.drain_edges([&](const EdgeSlot& e) { edges.push_back(edge_json(e)); });
    REQUIRE(edges.size() == 2);
    const auto fault = nlohmann::json::parse(edges[0]);
    CHECK(fault["kind"] == "fault");
    CHECK(fault["target"] == "adc.tas_mps");
    CHECK(fault["name"].get<std::string>().size() == 47);
    const auto health = nlohmann::json::parse(edges[1]);
    CHECK(health["to"] == "FAILED");
    CHECK(health["p"] == 2);
}

#include "bridge/config/bridge_config.hpp"

namespace {
hilgate::config::BridgeConfig parse_web(const std::string& web) {
    const std::string text = "[bench]\nname = \"w\"\n[web]\n" + web;
    return hilgate::config::parse_bridge_config(toml::parse(text, std::string_view("web.toml")), "web.toml");
}
std::string web_error(const std::string& web) {
    try {
        parse_web(web);
    } catch (const std::exception& e) {  // ConfigError: file:line: message
        return e.what();
    }
    return "";
}
}  // namespace

TEST_CASE("web: the [web] table, its defaults and its file:line errors") {
    const auto c = parse_web("port = 8088\n");
    REQUIRE(c.web);
    CHECK(c.web->address == "127.0.0.1");
    CHECK(c.web->port == 8088);
    CHECK(c.web->stream_hz == 20);
    CHECK(c.web->history_s == 600);
    CHECK_FALSE(parse_web("").web->token_file.size());
    CHECK(web_error("port = 70000\n").starts_with("web.toml:4:"));
    CHECK(web_error("stream_hz = 50\n").find("stream_hz is 10..20") != std::string::npos);
    CHECK(web_error("adress = \"127.0.0.1\"\n").find("web.toml:4: unknown key 'adress' in [web]") == 0);
    CHECK(web_error("address = \"bench.local\"\n").find("IPv4 literal") != std::string::npos);
    ::unsetenv("HILGATE_WEB_TOKEN");
    CHECK(web_error("address = \"0.0.0.0\"\n").find("needs a token of your own") != std::string::npos);
    CHECK(web_error("token_env = \"HILGATE_WEB_NO_SUCH_VARIABLE\"\n").find("is not set") != std::string::npos);
    ::setenv("HILGATE_WEB_TEST_TOKEN2", "0123456789abcdef0123", 1);
    CHECK(parse_web("address = \"0.0.0.0\"\ntoken_env = \"HILGATE_WEB_TEST_TOKEN2\"\n").web->address == "0.0.0.0");
    CHECK(web_error("token_file = \"/nonexistent/token\"\n").starts_with("web.toml:"));
}
