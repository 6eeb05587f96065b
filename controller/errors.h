// Bad user input in controller/: one message shape everywhere, "field = value: why", thrown as
// std::invalid_argument at construction or validation (never inside a solve).
#pragma once

#include <string>

namespace skein::controller {

[[noreturn]] void throw_invalid(const std::string& field, double value, const std::string& why);
[[noreturn]] void throw_invalid(const std::string& field, const std::string& value,
                                const std::string& why);
// A number as the messages print it (shortest round-trip form is not needed: 6 significant digits).
std::string num_text(double value);

}  // namespace skein::controller
