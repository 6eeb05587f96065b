#include "controller/errors.h"

#include <sstream>
#include <stdexcept>

namespace skein::controller {

void throw_invalid(const std::string& field, double value, const std::string& why) {
  std::ostringstream os;
  os << field << " = " << value << ": " << why;
  throw std::invalid_argument(os.str());
}

std::string num_text(double value) {
  std::ostringstream os;
  os << value;
  return os.str();
}

void throw_invalid(const std::string& field, const std::string& value, const std::string& why) {
  throw std::invalid_argument(field + " = " + value + ": " + why);
}

}  // namespace skein::controller
