#include <doctest/doctest.h>

#include <vector>

#include "drivers/sched/cpu_list.hpp"

using hilgate::sched::parse_cpu_list;
using hilgate::sched::to_cpu_list;

TEST_CASE("CPU lists: single CPUs, ranges and their mix, as taskset -c and isolcpus= write them") {
    CHECK(*parse_cpu_list("3") == std::vector{3});
    CHECK(*parse_cpu_list("0-3") == std::vector{0, 1, 2, 3});
    CHECK(*parse_cpu_list("1,3,5-7") == std::vector{1, 3, 5, 6, 7});
    CHECK(*parse_cpu_list(" 2 , 4 ") == std::vector{2, 4});
    CHECK(*parse_cpu_list("5,1-2,2") == std::vector{1, 2, 5});  // sorted, each once
    CHECK(*parse_cpu_list("1023") == std::vector{1023});
}

TEST_CASE("CPU lists: what is not a CPU or a range is an error naming the part") {
    for (const char* bad :
         {"", " ", "a", "1,,2", "3-1", "1-", "-1", "1024", "0-1024", "1.5", "2 3", "0x1", "1,"}) {
        const auto r = parse_cpu_list(bad);
        INFO("'" << bad << "'");
        REQUIRE_FALSE(r.has_value());
        CHECK(!r.error().empty());
    }
    CHECK(parse_cpu_list("1,x,2").error().find("'x'") != std::string::npos);
    CHECK(parse_cpu_list("4-2").error().find("'4-2'") != std::string::npos);
}

TEST_CASE("CPU lists are written back in their shortest form and parse to the same CPUs") {
    CHECK(to_cpu_list(std::vector{0, 1, 2, 5}) == "0-2,5");
    CHECK(to_cpu_list(std::vector{0, 1}) == "0-1");  // as /sys/devices/system/cpu/online writes it
    CHECK(to_cpu_list(std::vector{7}) == "7");
    CHECK(to_cpu_list(std::vector<int>{}).empty());
    for (const char* text : {"0-2,5", "1,3,5-7", "0,2-9,11,13-15"})
        CHECK(*parse_cpu_list(to_cpu_list(*parse_cpu_list(text))) == *parse_cpu_list(text));
}
