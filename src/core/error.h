// caerl::Error: the one exception type users see; carries a context ("file:line:col: key" or
// "Hopper-v4: step 17") in front of the message.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace caerl {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
  Error(const std::string& context, const std::string& message)
      : std::runtime_error(context.empty() ? message : context + ": " + message) {}
};

namespace detail {
template <class... Args>
std::string concat(Args&&... args) {
  std::ostringstream os;
  (os << ... << std::forward<Args>(args));
  return os.str();
}
}  // namespace detail

}  // namespace caerl

// throws caerl::Error with the streamed message when cond is false
#define CAERL_CHECK(cond, ...)                                               \
  do {                                                                       \
    if (!(cond)) throw ::caerl::Error(::caerl::detail::concat(__VA_ARGS__)); \
  } while (false)
