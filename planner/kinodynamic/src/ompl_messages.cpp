#include "omniplan/kinodynamic/ompl_messages.hpp"

#include <ompl/util/Console.h>

#include <ostream>

#include "omniplan/dynamics/error.hpp"

namespace omniplan {

struct OmplMessages::Handler : ompl::msg::OutputHandler {
  Handler(std::ostream& out, bool quiet, std::string prefix)
      : out(out), quiet(quiet), prefix(std::move(prefix)) {}
  void log(const std::string& text, ompl::msg::LogLevel level, const char*, int) override {
    if (quiet || level < ompl::msg::LOG_WARN) return;
    out << prefix << ": OMPL " << (level >= ompl::msg::LOG_ERROR ? "error" : "warning") << ": "
        << printable(text) << "\n";
  }
  std::ostream& out;
  bool quiet;
  std::string prefix;
};

OmplMessages::OmplMessages(std::ostream& out, bool quiet, std::string prefix)
    : handler_(std::make_unique<Handler>(out, quiet, std::move(prefix))) {
  ompl::msg::useOutputHandler(handler_.get());
}

OmplMessages::~OmplMessages() {
  ompl::msg::restorePreviousOutputHandler();
}

}  // namespace omniplan
