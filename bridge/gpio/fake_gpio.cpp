#include "bridge/gpio/fake_gpio.hpp"

#include <sys/eventfd.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <optional>
#include <stdexcept>
#include <utility>

namespace hilgate::gpio {

namespace {

using Chips = std::shared_ptr<std::vector<FakeChipState>>;

void signal_fd(int fd) {
    const std::uint64_t one = 1;
    if (fd >= 0) {
        [[maybe_unused]] auto n = ::write(fd, &one, sizeof one);
    }
}

void drain_fd(int fd) {
    std::uint64_t count = 0;
    if (fd >= 0) {
        [[maybe_unused]] auto n = ::read(fd, &count, sizeof count);
    }
}

class FakeLine final : public GpioLine {
  public:
    FakeLine(Chips chips, std::size_t chip, unsigned offset)
        : chips_(std::move(chips)), chip_(chip), offset_(offset) {}
    ~FakeLine() override {
        auto& line = state();
        if (line.event_fd >= 0) ::close(line.event_fd);
        line.event_fd = -1;
        line.requested = false;
        line.consumer.clear();
        line.queue.clear();
    }
    FakeLine(const FakeLine&) = delete;
    FakeLine& operator=(const FakeLine&) = delete;

    unsigned offset() const override { return offset_; }
    Result<int> get_value() override { return state().physical ^ (state().active_low ? 1 : 0); }
    Result<void> set_value(int value) override {
        auto& line = state();
        if (line.direction != Direction::output)
            return tl::unexpected(
                GpioError{GpioErrc::invalid_argument, EPERM, "fake: set_value on an input"});
        line.physical = (value ? 1 : 0) ^ (line.active_low ? 1 : 0);
        line.written.push_back(line.physical);
        return {};
    }
    int event_fd() const override { return chips_->at(chip_).lines[offset_].event_fd; }
    Result<std::size_t> read_events(std::span<EdgeEvent> out) override {
        auto& line = state();
        if (line.event_fd < 0)
            return tl::unexpected(GpioError{GpioErrc::invalid_argument, 0, "fake: no edge events requested"});
        std::size_t n = 0;
        while (n < out.size() && !line.queue.empty()) {
            out[n++] = line.queue.front();
            line.queue.pop_front();
        }
        if (line.queue.empty()) drain_fd(line.event_fd);
        return n;
    }

  private:
    FakeLineState& state() { return chips_->at(chip_).lines[offset_]; }
    Chips chips_;
    std::size_t chip_;
    unsigned offset_;
};

class FakeChip final : public GpioChip {
  public:
    FakeChip(Chips chips, std::size_t chip) : chips_(std::move(chips)), chip_(chip) {}
    const ChipInfo& info() const override { return chips_->at(chip_).info; }
    Result<LineInfo> line_info(unsigned offset) override {
        if (auto bad = check(offset)) return tl::unexpected(*bad);
        const auto& line = chips_->at(chip_).lines[offset];
        return LineInfo{offset,         line.name,       line.consumer, !line.consumer.empty(),
                        line.direction, line.active_low, line.bias};
    }
    Result<unsigned> find_line(std::string_view name) override {
        unsigned offset = 0;
        auto [ptr, ec] = std::from_chars(name.data(), name.data() + name.size(), offset);
        if (!name.empty() && ec == std::errc{} && ptr == name.data() + name.size()) {
            if (auto bad = check(offset)) return tl::unexpected(*bad);
            return offset;
        }
        const auto& lines = chips_->at(chip_).lines;
        for (unsigned i = 0; i < lines.size(); ++i)
            if (lines[i].name == name) return i;
        return tl::unexpected(GpioError{GpioErrc::line_not_found, ENOENT,
                                        info().name + ": no line named '" + std::string(name) + "'"});
    }
    Result<std::unique_ptr<GpioLine>> request_input(unsigned offset, const InputSettings& settings,
                                                    std::string_view consumer) override {
        auto claimed = claim(offset, consumer, Direction::input, settings.active_low, settings.bias);
        if (!claimed) return tl::unexpected(claimed.error());
        auto& line = chips_->at(chip_).lines[offset];
        if (settings.bias == Bias::pull_up) line.physical = 1;
        if (settings.bias == Bias::pull_down) line.physical = 0;
        line.edge = settings.edge;
        if (settings.edge != Edge::none) line.event_fd = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
        return std::make_unique<FakeLine>(chips_, chip_, offset);
    }
    Result<std::unique_ptr<GpioLine>> request_output(unsigned offset, const OutputSettings& settings,
                                                     std::string_view consumer) override {
        auto claimed = claim(offset, consumer, Direction::output, settings.active_low, settings.bias);
        if (!claimed) return tl::unexpected(claimed.error());
        auto& line = chips_->at(chip_).lines[offset];
        line.physical = (settings.initial_value ? 1 : 0) ^ (settings.active_low ? 1 : 0);
        line.written.push_back(line.physical);
        return std::make_unique<FakeLine>(chips_, chip_, offset);
    }

  private:
    std::optional<GpioError> check(unsigned offset) const {
        if (offset < chips_->at(chip_).lines.size()) return std::nullopt;
        return GpioError{GpioErrc::line_not_found, EINVAL,
                         info().name + " line " + std::to_string(offset) + ": no such line"};
    }
    Result<void> claim(unsigned offset, std::string_view consumer, Direction direction, bool active_low,
                       Bias bias) {
        if (auto bad = check(offset)) return tl::unexpected(*bad);
        auto& line = chips_->at(chip_).lines[offset];
        if (!line.consumer.empty() || line.requested)
            return tl::unexpected(GpioError{
                GpioErrc::line_busy, EBUSY,
                info().name + " line " + std::to_string(offset) + ": busy (" + line.consumer + ")"});
        line.requested = true;
        line.consumer = std::string(consumer);
        line.direction = direction;
        line.active_low = active_low;
        line.bias = bias;
        line.written.clear();
        return {};
    }
    Chips chips_;
    std::size_t chip_;
};

}  // namespace

FakeGpioBackend::FakeGpioBackend() : chips_(std::make_shared<std::vector<FakeChipState>>()) {}

void FakeGpioBackend::add_chip(std::string name, std::string label, std::vector<std::string> line_names) {
    FakeChipState chip;
    chip.info = ChipInfo{name, std::move(label), "/dev/" + name, static_cast<unsigned>(line_names.size())};
    for (auto& line_name : line_names) {
        FakeLineState line;
        line.name = std::move(line_name);
        chip.lines.push_back(std::move(line));
    }
    chips_->push_back(std::move(chip));
}

FakeLineState& FakeGpioBackend::line(std::string_view chip, unsigned offset) {
    for (auto& c : *chips_)
        if (c.info.name == chip || c.info.label == chip) return c.lines.at(offset);
    throw std::out_of_range("fake gpio: no chip " + std::string(chip));
}

void FakeGpioBackend::drive(std::string_view chip, unsigned offset, int physical_level, Timestamp t) {
    auto& pin = line(chip, offset);
    physical_level = physical_level ? 1 : 0;
    if (pin.direction == Direction::output && pin.requested) return;  // an output's own drive wins
    if (physical_level == pin.physical) return;
    pin.physical = physical_level;
    if (!pin.requested || pin.edge == Edge::none) return;
    const Edge edge = (physical_level ^ (pin.active_low ? 1 : 0)) ? Edge::rising : Edge::falling;
    if (pin.edge != Edge::both && pin.edge != edge) return;
    if (pin.queue.size() >= kQueueDepth) {
        ++pin.dropped;
        return;
    }
    pin.queue.push_back(EdgeEvent{edge, t});
    signal_fd(pin.event_fd);
}

void FakeGpioBackend::hold_by_other(std::string_view chip, unsigned offset, std::string consumer) {
    line(chip, offset).consumer = std::move(consumer);
}

Result<std::vector<ChipInfo>> FakeGpioBackend::list_chips() {
    if (chips_->empty())
        return tl::unexpected(GpioError{GpioErrc::no_chips, ENOENT, "no GPIO chips found (fake)"});
    std::vector<ChipInfo> out;
    for (const auto& chip : *chips_) out.push_back(chip.info);
    return out;
}

Result<std::unique_ptr<GpioChip>> FakeGpioBackend::open_chip(std::string_view chip) {
    if (chips_->empty())
        return tl::unexpected(GpioError{GpioErrc::no_chips, ENOENT, "no GPIO chips found (fake)"});
    for (std::size_t i = 0; i < chips_->size(); ++i) {
        const auto& info = (*chips_)[i].info;
        if (info.name == chip || info.label == chip || info.path == chip ||
            info.name == "gpiochip" + std::string(chip))
            return std::make_unique<FakeChip>(chips_, i);
    }
    return tl::unexpected(
        GpioError{GpioErrc::chip_not_found, ENOENT, "no GPIO chip '" + std::string(chip) + "'"});
}

}  // namespace hilgate::gpio
