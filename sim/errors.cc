#include "sim/errors.h"

#include <sstream>
#include <stdexcept>

namespace skein::sim {

void throw_invalid_value(const std::string& what, double value, const std::string& why) {
  std::ostringstream s;
  s.precision(17);
  s << what << " = " << value << ": " << why;
  throw std::invalid_argument(s.str());
}

}  // namespace skein::sim
