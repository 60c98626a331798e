// OmplMessages: OMPL's warnings and errors one escaped line each at the program's level, nothing
// with --quiet, informs dropped, the previous handler back afterwards (issue 12, finding 11).
#include <ompl/util/Console.h>

#include <catch2/catch.hpp>
#include <sstream>

#include "omniplan/kinodynamic/ompl_messages.hpp"

namespace omniplan {
namespace {

// Counts what reaches the handler in place before an OmplMessages.
struct CountingHandler : ompl::msg::OutputHandler {
  void log(const std::string&, ompl::msg::LogLevel, const char*, int) override { ++messages; }
  int messages = 0;
};

// What an OmplMessages writes while OMPL logs at every level, with OMPL's level at debug.
std::string writtenAtEveryLevel(bool quiet) {
  const ompl::msg::LogLevel saved = ompl::msg::getLogLevel();
  ompl::msg::setLogLevel(ompl::msg::LOG_DEBUG);
  std::ostringstream out;
  {
    const OmplMessages messages(out, quiet, "plan");
    OMPL_DEBUG("debug line");
    OMPL_INFORM("SST: Created %u states", 12u);
    OMPL_WARN("SST: two\nlines");
    OMPL_ERROR("SST: There are no valid initial states!");
  }
  ompl::msg::setLogLevel(saved);
  return out.str();
}

}  // namespace

TEST_CASE("OMPL warnings and errors become one escaped line each, informs are dropped",
          "[kinodynamic][ompl_messages]") {
  REQUIRE(writtenAtEveryLevel(false) ==
          "plan: OMPL warning: SST: two\\nlines\n"
          "plan: OMPL error: SST: There are no valid initial states!\n");
}

TEST_CASE("with quiet, nothing of OMPL's is written", "[kinodynamic][ompl_messages]") {
  REQUIRE(writtenAtEveryLevel(true).empty());
}

TEST_CASE("the handler from before comes back afterwards", "[kinodynamic][ompl_messages]") {
  CountingHandler before;
  ompl::msg::useOutputHandler(&before);
  std::ostringstream out;
  {
    const OmplMessages messages(out, true, "plan");
    OMPL_ERROR("inside");
  }
  OMPL_ERROR("after");
  ompl::msg::restorePreviousOutputHandler();
  REQUIRE(before.messages == 1);
  REQUIRE(out.str().empty());
}

}  // namespace omniplan
