// The serial transports on real ptys (the kernel's, not a fake) and the reconnect logic on virtual time.
#include <doctest/doctest.h>
#include <fcntl.h>
#include <pty.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <cstdlib>
#include <deque>
#include <fstream>
#include <string>
#include <vector>

#include "drivers/serial/byte_stream.hpp"
#include "drivers/serial/open.hpp"
#include "drivers/serial/reconnecting_stream.hpp"
#include "drivers/serial/termios_port.hpp"
#include "drivers/serial/virtual_bus.hpp"

using namespace hilgate::serial;
using namespace std::chrono_literals;

namespace {

std::string temp_dir() {
    char pattern[] = "/tmp/hilgate-serial-XXXXXX";
    REQUIRE(::mkdtemp(pattern) != nullptr);
    return pattern;
}

std::span<const std::byte> as_bytes(std::string_view s) {
    return std::as_bytes(std::span(s.data(), s.size()));
}

std::string read_some(ByteStream& s, std::size_t want) {
    std::string out;
    std::byte buf[256];
    const auto deadline = Clock::now() + 2s;
    while (out.size() < want && Clock::now() < deadline) {
        auto n = s.read_for(buf, deadline);
        REQUIRE(n.has_value());
        out.append(reinterpret_cast<const char*>(buf), *n);
    }
    return out;
}

}  // namespace

TEST_CASE("termios backend on a kernel pty: raw bytes both ways, hang-up reported as disconnected") {
    int master = -1, slave = -1;
    REQUIRE(::openpty(&master, &slave, nullptr, nullptr, nullptr) == 0);
    const std::string name = ::ttyname(slave);
    ::close(slave);
    REQUIRE(is_pty(name));
    auto port = open_serial(name, {});
    REQUIRE(port.has_value());
    // bytes a cooked tty would eat or translate: NUL, CR, ^C, ^D, 0xFF
    const std::string binary("\x00\r\n\x03\x04\xff", 6);
    REQUIRE(::write(master, binary.data(), binary.size()) == 6);
    CHECK(read_some(**port, 6) == binary);
    REQUIRE((*port)->write_all(as_bytes(binary), Clock::now() + 1s) == 6u);
    char back[6];
    REQUIRE(::read(master, back, 6) == 6);
    CHECK(std::string(back, 6) == binary);
    std::byte buf[8];
    CHECK((*port)->read(buf) == 0u);  // nothing now, and not a hang-up
    ::close(master);
    auto gone = (*port)->read(buf);
    REQUIRE_FALSE(gone.has_value());
    CHECK(gone.error().kind == IoErrorKind::disconnected);
}

TEST_CASE("FdStream releases its fd through the close hook, once, and not through ::close") {
    int master = -1, slave = -1;
    REQUIRE(::openpty(&master, &slave, nullptr, nullptr, nullptr) == 0);
    ::fcntl(slave, F_SETFL, O_NONBLOCK);
    REQUIRE(configure_tty(slave, {}, "/dev/pts/test"));
    std::vector<int> closed;
    {
        FdStream stream(slave, "/dev/pts/test", [&](int fd) { closed.push_back(fd); });
        REQUIRE(::write(master, "x", 1) == 1);
        CHECK(read_some(stream, 1) == "x");
    }
    REQUIRE(closed.size() == 1);
    CHECK(closed[0] == slave);
    CHECK(::fcntl(slave, F_GETFD) != -1);  // the hook did not close it, so the fd is still open
    ::close(slave);
    const int copy = ::dup(master);
    REQUIRE(copy >= 0);
    { FdStream plain(copy, "/dev/ptmx"); }
    CHECK(::fcntl(copy, F_GETFD) == -1);  // the default closes with ::close
    ::close(master);
}

TEST_CASE("libserialport refuses a pty (why the termios backend exists); a bad baud is unsupported") {
    int master = -1, slave = -1;
    REQUIRE(::openpty(&master, &slave, nullptr, nullptr, nullptr) == 0);
    const std::string name = ::ttyname(slave);
    auto lsp = open_serial(name, {}, Backend::libserialport);
    REQUIRE_FALSE(lsp.has_value());
    CHECK(lsp.error().kind == IoErrorKind::not_found);
    SerialSettings odd_baud;
    odd_baud.baud = 12345;
    auto bad = open_serial(name, odd_baud, Backend::termios);
    REQUIRE_FALSE(bad.has_value());
    CHECK(bad.error().kind == IoErrorKind::unsupported);
    auto missing = open_serial("/dev/hilgate-does-not-exist", {});
    REQUIRE_FALSE(missing.has_value());
    CHECK(missing.error().kind == IoErrorKind::not_found);
    ::close(master);
    ::close(slave);
}

TEST_CASE("virtual bus: publishes the slave as a symlink, talks both ways, removes only its own link") {
    const std::string dir = temp_dir();
    const std::string link = dir + "/adc-a429";
    {
        auto bus = VirtualSerialBus::create(link);
        REQUIRE(bus.has_value());
        char target[256] = {};
        REQUIRE(::readlink(link.c_str(), target, sizeof target - 1) > 0);
        CHECK(std::string(target) == (*bus)->slave_path());
        auto client = open_serial(link, {});  // through the symlink: auto picks termios for the pty
        REQUIRE(client.has_value());
        REQUIRE((*bus)->write_all(as_bytes("to-sut"), Clock::now() + 1s) == 6u);
        CHECK(read_some(**client, 6) == "to-sut");
        REQUIRE((*client)->write_all(as_bytes("from-sut"), Clock::now() + 1s) == 8u);
        CHECK(read_some(**bus, 8) == "from-sut");
        // a second bus at the same path replaces a stale link but the first bus must not delete the new one
        auto second = VirtualSerialBus::create(link);
        REQUIRE(second.has_value());
        bus->reset();
        struct stat st {};
        CHECK(::lstat(link.c_str(), &st) == 0);
    }
    struct stat st {};
    CHECK(::lstat(link.c_str(), &st) != 0);
    std::ofstream(dir + "/file") << "keep me";
    auto clobber = VirtualSerialBus::create(dir + "/file");
    REQUIRE_FALSE(clobber.has_value());
    CHECK(std::ifstream(dir + "/file").good());
}

TEST_CASE("reconnect: exponential backoff on virtual time, counters, writes dropped while away") {
    auto now = Clock::time_point{} + 1h;
    std::deque<bool> outcomes{false, false, false, true};
    std::vector<Clock::time_point> attempts;
    std::vector<std::string> log;
    ReconnectingStream rs(
        "/dev/ttyFAKE",
        [&]() -> tl::expected<std::unique_ptr<ByteStream>, IoError> {
            attempts.push_back(now);
            const bool ok = !outcomes.empty() && outcomes.front();
            if (!outcomes.empty()) outcomes.pop_front();
            if (!ok) return tl::unexpected(IoError{IoErrorKind::not_found, 0, "gone"});
            int master = -1, slave = -1;
            ::openpty(&master, &slave, nullptr, nullptr, nullptr);
            ::close(master);  // the stream will see EIO at once: a device that vanishes again
            ::fcntl(slave, F_SETFL, O_NONBLOCK);
            return std::make_unique<FdStream>(slave, "/dev/ttyFAKE");
        },
        Backoff{100ms, 300ms, 2.0}, [&] { return now; }, [&](const std::string& l) { log.push_back(l); });
    std::byte buf[4];
    CHECK(rs.read(buf) == 0u);  // attempt 1 at t0 fails; next at +100
    CHECK(rs.fd() == -1);
    now += 99ms;
    CHECK_FALSE(rs.poll());
    now += 1ms;
    CHECK_FALSE(rs.poll());  // attempt 2 at +100 fails; next at +300
    now += 200ms;
    CHECK_FALSE(rs.poll());  // attempt 3 at +300 fails; delay capped at 300 -> next at +600
    now += 299ms;
    CHECK_FALSE(rs.poll());
    now += 1ms;
    CHECK(rs.poll());  // attempt 4 at +600 succeeds
    CHECK(rs.counters().failed_opens == 3);
    CHECK(rs.counters().reopens == 1);
    CHECK(rs.generation() == 1);
    CHECK(rs.fd() >= 0);
    CHECK(rs.read(buf) == 0u);  // EIO from the closed peer: counted as a disconnect, not an error
    CHECK(rs.counters().disconnects == 1);
    CHECK_FALSE(rs.connected());
    CHECK(rs.write(std::as_bytes(std::span("abc", 3))) == 3u);
    CHECK(rs.counters().bytes_dropped == 3);
    REQUIRE(attempts.size() == 4);
    CHECK(attempts[1] - attempts[0] == 100ms);
    CHECK(attempts[2] - attempts[1] == 200ms);
    CHECK(attempts[3] - attempts[2] == 300ms);
    CHECK(log.size() == 2);  // one line for the reopen, one for the disconnect
}

TEST_CASE("reconnect on a real virtual bus that goes away and comes back at the same link") {
    const std::string link = temp_dir() + "/ins";
    auto bus = VirtualSerialBus::create(link);
    REQUIRE(bus.has_value());
    auto now = Clock::now();
    ReconnectingStream rs(
        link, [&] { return open_serial(link, {}); }, Backoff{50ms, 50ms, 1.0}, [&] { return now; },
        [](const std::string&) {});
    REQUIRE(rs.poll());
    REQUIRE((*bus)->write_all(as_bytes("one"), Clock::now() + 1s) == 3u);
    CHECK(read_some(rs, 3) == "one");
    bus->reset();  // unplugged
    std::byte buf[8];
    CHECK(rs.read(buf) == 0u);
    CHECK(rs.counters().disconnects == 1);
    auto again = VirtualSerialBus::create(link);
    REQUIRE(again.has_value());
    CHECK_FALSE(rs.poll());  // backoff not over
    now += 50ms;
    REQUIRE(rs.poll());
    CHECK(rs.generation() == 2);
    REQUIRE((*again)->write_all(as_bytes("two"), Clock::now() + 1s) == 3u);
    CHECK(read_some(rs, 3) == "two");
}

TEST_CASE("settings parser") {
    auto s = parse_settings(921600, "7E2", "rtscts");
    REQUIRE(s.has_value());
    CHECK(s->baud == 921600);
    CHECK(s->data_bits == 7);
    CHECK(s->parity == Parity::even);
    CHECK(s->stop_bits == 2);
    CHECK(s->flow_control == FlowControl::rts_cts);
    CHECK_FALSE(parse_settings(115200, "8X1", "none").has_value());
    CHECK_FALSE(parse_settings(115200, "9N1", "none").has_value());
    CHECK_FALSE(parse_settings(115200, "8N1", "dtr").has_value());
    CHECK_FALSE(parse_settings(0, "8N1", "none").has_value());
}

TEST_CASE(
    "libserialport backend on a real UART pair (HILGATE_UART_PAIR=/dev/ttyS1:/dev/ttyS2, set in the VM)") {
    const char* pair = std::getenv("HILGATE_UART_PAIR");
    if (!pair) {
        MESSAGE("HILGATE_UART_PAIR not set: runs in tests/vm/serial_uart_vmtest.sh");
        return;
    }
    const std::string both(pair);
    const std::string a = both.substr(0, both.find(':')), b = both.substr(both.find(':') + 1);
    const std::string link =
        std::string(std::getenv("HILGATE_VM_RUN") ? std::getenv("HILGATE_VM_RUN") : "/tmp") + "/uart-b";
    ::unlink(link.c_str());
    REQUIRE(::symlink(b.c_str(), link.c_str()) == 0);
    SerialSettings s;
    s.baud = 57600;
    s.data_bits = 7;
    s.parity = Parity::even;
    s.stop_bits = 2;
    auto tx = open_serial(a, s, Backend::libserialport);
    auto rx = open_serial(link, s, Backend::libserialport);  // through a symlink: realpath makes this work
    // doctest evaluates the message of a passing assert too (with -s): error() only when there is one
    REQUIRE_MESSAGE(tx.has_value(), (tx ? std::string() : tx.error().message));
    REQUIRE_MESSAGE(rx.has_value(), (rx ? std::string() : rx.error().message));
    CHECK_FALSE(is_pty(a));
    termios t{};
    REQUIRE(::tcgetattr((*rx)->fd(), &t) == 0);
    CHECK(::cfgetospeed(&t) == B57600);
    CHECK((t.c_cflag & CSIZE) == CS7);
    CHECK((t.c_cflag & (PARENB | PARODD)) == PARENB);
    CHECK((t.c_cflag & CSTOPB) != 0);
    const std::string text = "7-bit even parity through a 16550";
    REQUIRE((*tx)->write_all(as_bytes(text), Clock::now() + 2s) == text.size());
    CHECK(read_some(**rx, text.size()) == text);
    ::unlink(link.c_str());
}
