#include "drivers/gpiod/libgpiod_v1.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <gpiod.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <optional>
#include <utility>

namespace hilgate::gpio {

namespace {

using ChipHandle = std::shared_ptr<gpiod_chip>;

GpioErrc errc_of(int err) {
    switch (err) {
        case ENOENT:
            return GpioErrc::chip_not_found;
        case EACCES:
        case EPERM:
            return GpioErrc::permission_denied;
        case ENOTTY:
        case ENODEV:
            return GpioErrc::not_a_chip;
        case EBUSY:
            return GpioErrc::line_busy;
        case EINVAL:
            return GpioErrc::invalid_argument;
        case EOPNOTSUPP:
            return GpioErrc::not_supported;
        default:
            return GpioErrc::io;
    }
}

GpioError os_error(int err, std::string what) {
    std::string message = std::move(what) + ": " + std::strerror(err);
    if (err == EACCES || err == EPERM) message += " (join group 'gpio'; see udev/60-hilgate-gpio.rules)";
    return GpioError{errc_of(err), err, std::move(message)};
}

// The v1 uAPI takes bias flags only from Linux 5.5, and only where the pin controller supports them.
GpioError request_error(int err, std::string what, Bias bias) {
    GpioError error = os_error(err, std::move(what));
    if (err == EINVAL && bias != Bias::as_is) error.message += " (bias needs Linux 5.5+ and driver support)";
    return error;
}

std::optional<unsigned> parse_unsigned(std::string_view text) {
    unsigned value = 0;
    const auto* end = text.data() + text.size();
    auto [ptr, ec] = std::from_chars(text.data(), end, value);
    if (text.empty() || ec != std::errc{} || ptr != end) return std::nullopt;
    return value;
}

// gpiochipN entries of dev_dir, in number order.
std::vector<std::pair<unsigned, std::string>> scan_chips(const std::string& dev_dir) {
    std::vector<std::pair<unsigned, std::string>> found;
    DIR* dir = ::opendir(dev_dir.c_str());
    if (!dir) return found;
    while (const dirent* entry = ::readdir(dir)) {
        const std::string_view name = entry->d_name;
        if (!name.starts_with("gpiochip")) continue;
        if (auto number = parse_unsigned(name.substr(8))) found.emplace_back(*number, std::string(name));
    }
    ::closedir(dir);
    std::sort(found.begin(), found.end());
    return found;
}

GpioError no_chips_error(const std::string& dev_dir) {
    return GpioError{GpioErrc::no_chips, ENOENT,
                     "no GPIO chips found (" + dev_dir +
                         "/gpiochip*): this kernel exposes no GPIO character device (no GPIO driver, "
                         "gpio-sim or gpio-mockup loaded)"};
}

Bias bias_of(int v1_bias) {
    switch (v1_bias) {
        case GPIOD_LINE_BIAS_DISABLE:
            return Bias::disable;
        case GPIOD_LINE_BIAS_PULL_UP:
            return Bias::pull_up;
        case GPIOD_LINE_BIAS_PULL_DOWN:
            return Bias::pull_down;
        default:
            return Bias::as_is;
    }
}

int request_type_of(Edge edge) {
    switch (edge) {
        case Edge::none:
            return GPIOD_LINE_REQUEST_DIRECTION_INPUT;
        case Edge::rising:
            return GPIOD_LINE_REQUEST_EVENT_RISING_EDGE;
        case Edge::falling:
            return GPIOD_LINE_REQUEST_EVENT_FALLING_EDGE;
        case Edge::both:
            return GPIOD_LINE_REQUEST_EVENT_BOTH_EDGES;
    }
    return GPIOD_LINE_REQUEST_DIRECTION_INPUT;
}

class V1Line final : public GpioLine {
  public:
    V1Line(ChipHandle chip, gpiod_line* line, std::string where, int event_fd)
        : chip_(std::move(chip)), line_(line), where_(std::move(where)), event_fd_(event_fd) {}
    ~V1Line() override { gpiod_line_release(line_); }
    V1Line(const V1Line&) = delete;
    V1Line& operator=(const V1Line&) = delete;

    unsigned offset() const override { return gpiod_line_offset(line_); }
    Result<int> get_value() override {
        const int value = gpiod_line_get_value(line_);
        if (value < 0) return tl::unexpected(os_error(errno, where_ + ": read value"));
        return value;
    }
    Result<void> set_value(int value) override {
        if (gpiod_line_set_value(line_, value ? 1 : 0) < 0)
            return tl::unexpected(os_error(errno, where_ + ": set value"));
        return {};
    }
    int event_fd() const override { return event_fd_; }
    Result<std::size_t> read_events(std::span<EdgeEvent> out) override;

  private:
    ChipHandle chip_;  // a gpiod_line belongs to its chip, which must outlive it
    gpiod_line* line_;
    std::string where_;
    int event_fd_;
};

Result<std::size_t> V1Line::read_events(std::span<EdgeEvent> out) {
    if (event_fd_ < 0)
        return tl::unexpected(GpioError{GpioErrc::invalid_argument, 0, where_ + ": no edge events"});
    std::array<gpiod_line_event, 16> raw{};
    std::size_t total = 0;
    while (total < out.size()) {
        const auto want = static_cast<unsigned>(std::min(raw.size(), out.size() - total));
        const int got = gpiod_line_event_read_fd_multiple(event_fd_, raw.data(), want);
        if (got < 0) {
            if (errno == EAGAIN || errno == EWOULDBLOCK) break;
            return tl::unexpected(os_error(errno, where_ + ": read events"));
        }
        for (int i = 0; i < got; ++i) {
            const auto& ev = raw[static_cast<std::size_t>(i)];
            out[total++] =
                EdgeEvent{ev.event_type == GPIOD_LINE_EVENT_RISING_EDGE ? Edge::rising : Edge::falling,
                          std::chrono::seconds(ev.ts.tv_sec) + std::chrono::nanoseconds(ev.ts.tv_nsec)};
        }
        if (static_cast<unsigned>(got) < want) break;
    }
    return total;
}

class V1Chip final : public GpioChip {
  public:
    V1Chip(ChipHandle chip, ChipInfo info) : chip_(std::move(chip)), info_(std::move(info)) {}
    const ChipInfo& info() const override { return info_; }
    Result<LineInfo> line_info(unsigned offset) override;
    Result<unsigned> find_line(std::string_view line) override;
    Result<std::unique_ptr<GpioLine>> request_input(unsigned offset, const InputSettings& settings,
                                                    std::string_view consumer) override;
    Result<std::unique_ptr<GpioLine>> request_output(unsigned offset, const OutputSettings& settings,
                                                     std::string_view consumer) override;

  private:
    Result<gpiod_line*> line_at(unsigned offset);
    std::string where(unsigned offset) const { return info_.name + " line " + std::to_string(offset); }
    ChipHandle chip_;
    ChipInfo info_;
};

Result<gpiod_line*> V1Chip::line_at(unsigned offset) {
    if (offset >= info_.num_lines)
        return tl::unexpected(GpioError{
            GpioErrc::line_not_found, 0,
            where(offset) + ": no such line (the chip has " + std::to_string(info_.num_lines) + ")"});
    gpiod_line* line = gpiod_chip_get_line(chip_.get(), offset);
    if (!line) return tl::unexpected(os_error(errno, where(offset)));
    return line;
}

Result<LineInfo> V1Chip::line_info(unsigned offset) {
    auto line = line_at(offset);
    if (!line) return tl::unexpected(line.error());
    if (gpiod_line_update(*line) < 0) return tl::unexpected(os_error(errno, where(offset) + ": line info"));
    const char* name = gpiod_line_name(*line);
    const char* consumer = gpiod_line_consumer(*line);
    return LineInfo{
        offset,
        name ? name : "",
        consumer ? consumer : "",
        gpiod_line_is_used(*line),
        gpiod_line_direction(*line) == GPIOD_LINE_DIRECTION_OUTPUT ? Direction::output : Direction::input,
        gpiod_line_active_state(*line) == GPIOD_LINE_ACTIVE_STATE_LOW,
        bias_of(gpiod_line_bias(*line))};
}

Result<unsigned> V1Chip::find_line(std::string_view line) {
    if (auto offset = parse_unsigned(line)) {
        if (*offset >= info_.num_lines)
            return tl::unexpected(GpioError{
                GpioErrc::line_not_found, 0,
                where(*offset) + ": no such line (the chip has " + std::to_string(info_.num_lines) + ")"});
        return *offset;
    }
    const std::string name(line);
    gpiod_line* found = gpiod_chip_find_line(chip_.get(), name.c_str());
    if (!found)
        return tl::unexpected(
            GpioError{GpioErrc::line_not_found, errno, info_.name + ": no line named '" + name + "'"});
    return gpiod_line_offset(found);
}

Result<std::unique_ptr<GpioLine>> V1Chip::request_input(unsigned offset, const InputSettings& settings,
                                                        std::string_view consumer) {
    auto line = line_at(offset);
    if (!line) return tl::unexpected(line.error());
    const std::string who(consumer);
    const gpiod_line_request_config config{
        who.c_str(), request_type_of(settings.edge),
        v1_request_flags(settings.active_low, settings.bias, Drive::push_pull)};
    if (gpiod_line_request(*line, &config, 0) < 0)
        return tl::unexpected(request_error(errno, where(offset) + ": request input", settings.bias));
    int fd = -1;
    if (settings.edge != Edge::none) {
        fd = gpiod_line_event_get_fd(*line);
        // The bridge's epoll loop must never block in a read.
        if (fd >= 0) ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK);
    }
    return std::make_unique<V1Line>(chip_, *line, where(offset), fd);
}

Result<std::unique_ptr<GpioLine>> V1Chip::request_output(unsigned offset, const OutputSettings& settings,
                                                         std::string_view consumer) {
    auto line = line_at(offset);
    if (!line) return tl::unexpected(line.error());
    const std::string who(consumer);
    const gpiod_line_request_config config{
        who.c_str(), GPIOD_LINE_REQUEST_DIRECTION_OUTPUT,
        v1_request_flags(settings.active_low, settings.bias, settings.drive)};
    if (gpiod_line_request(*line, &config, settings.initial_value ? 1 : 0) < 0)
        return tl::unexpected(request_error(errno, where(offset) + ": request output", settings.bias));
    return std::make_unique<V1Line>(chip_, *line, where(offset), -1);
}

class V1Backend final : public GpioBackend {
  public:
    explicit V1Backend(std::string dev_dir) : dev_dir_(std::move(dev_dir)) {}
    Result<std::vector<ChipInfo>> list_chips() override;
    Result<std::unique_ptr<GpioChip>> open_chip(std::string_view chip) override;

  private:
    Result<std::unique_ptr<V1Chip>> open_path(const std::string& path);
    std::string dev_dir_;
};

Result<std::unique_ptr<V1Chip>> V1Backend::open_path(const std::string& path) {
    gpiod_chip* raw = gpiod_chip_open(path.c_str());
    if (!raw) {
        const int err = errno;
        if (err == ENOTTY || err == ENODEV)
            return tl::unexpected(
                GpioError{GpioErrc::not_a_chip, err, path + ": not a GPIO character device"});
        return tl::unexpected(os_error(err, path));
    }
    ChipHandle chip(raw, gpiod_chip_close);
    ChipInfo info{gpiod_chip_name(raw), gpiod_chip_label(raw), path, gpiod_chip_num_lines(raw)};
    return std::make_unique<V1Chip>(std::move(chip), std::move(info));
}

Result<std::vector<ChipInfo>> V1Backend::list_chips() {
    const auto found = scan_chips(dev_dir_);
    if (found.empty()) return tl::unexpected(no_chips_error(dev_dir_));
    std::vector<ChipInfo> chips;
    for (const auto& [number, name] : found) {
        auto chip = open_path(dev_dir_ + "/" + name);
        if (!chip) return tl::unexpected(chip.error());
        chips.push_back((*chip)->info());
    }
    return chips;
}

Result<std::unique_ptr<GpioChip>> V1Backend::open_chip(std::string_view chip) {
    if (chip.find('/') != std::string_view::npos) return open_path(std::string(chip));
    const auto found = scan_chips(dev_dir_);
    if (found.empty()) return tl::unexpected(no_chips_error(dev_dir_));
    const auto number = parse_unsigned(chip);
    std::string names;
    for (const auto& [n, name] : found) {
        if (name == chip || (number && *number == n)) return open_path(dev_dir_ + "/" + name);
        names += (names.empty() ? "" : ", ") + name;
    }
    // Not a name or number: try it as a label, which means opening every chip.
    std::optional<GpioError> unreadable;
    for (const auto& [n, name] : found) {
        auto opened = open_path(dev_dir_ + "/" + name);
        if (opened && (*opened)->info().label == chip) return std::move(*opened);
        if (!opened && !unreadable) unreadable = opened.error();
    }
    if (unreadable) return tl::unexpected(*unreadable);  // the label may be on a chip we could not open
    return tl::unexpected(
        GpioError{GpioErrc::chip_not_found, ENOENT,
                  "no GPIO chip named or labelled '" + std::string(chip) + "' (have: " + names + ")"});
}

}  // namespace

int v1_request_flags(bool active_low, Bias bias, Drive drive) {
    int flags = active_low ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0;
    if (bias == Bias::disable) flags |= GPIOD_LINE_REQUEST_FLAG_BIAS_DISABLE;
    if (bias == Bias::pull_up) flags |= GPIOD_LINE_REQUEST_FLAG_BIAS_PULL_UP;
    if (bias == Bias::pull_down) flags |= GPIOD_LINE_REQUEST_FLAG_BIAS_PULL_DOWN;
    if (drive == Drive::open_drain) flags |= GPIOD_LINE_REQUEST_FLAG_OPEN_DRAIN;
    if (drive == Drive::open_source) flags |= GPIOD_LINE_REQUEST_FLAG_OPEN_SOURCE;
    return flags;
}

std::unique_ptr<GpioBackend> make_libgpiod_v1_backend(std::string dev_dir) {
    return std::make_unique<V1Backend>(std::move(dev_dir));
}

std::string_view libgpiod_version() {
    return gpiod_version_string();
}

}  // namespace hilgate::gpio
