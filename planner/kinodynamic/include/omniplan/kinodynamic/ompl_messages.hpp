#pragma once
// OMPL's console messages at a program's own level, for the lifetime of one object: each warning
// or error one escaped line on `out` ("<prefix>: OMPL warning: …"), nothing at all when quiet, and
// OMPL's informs and debug output dropped. OMPL's own handler writes two lines per message
// whatever the program's --quiet says.
#include <iosfwd>
#include <memory>
#include <string>

namespace omniplan {

class OmplMessages {
 public:
  OmplMessages(std::ostream& out, bool quiet, std::string prefix);
  ~OmplMessages();  // restores the handler from before
  OmplMessages(const OmplMessages&) = delete;
  OmplMessages& operator=(const OmplMessages&) = delete;

 private:
  struct Handler;  // an ompl::msg::OutputHandler (OMPL stays out of public headers)
  std::unique_ptr<Handler> handler_;
};

}  // namespace omniplan
