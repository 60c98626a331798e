#pragma once
// Checks of SVG text shared by the report tests (header-only).
#include <catch2/catch.hpp>

#include <string>
#include <vector>

namespace omniplan::test {

// Minimal XML well-formedness: tags nest, attribute values are quoted, '&' starts an entity,
// and no raw '<' appears in text.
inline void requireWellFormed(const std::string& xml) {
  std::vector<std::string> stack;
  std::size_t i = 0;
  while (i < xml.size()) {
    if (xml[i] == '&') {
      const std::size_t semi = xml.find(';', i);
      REQUIRE(semi != std::string::npos);
      const std::string entity = xml.substr(i, semi - i + 1);
      INFO("entity " << entity);
      const bool named = entity == "&amp;" || entity == "&lt;" || entity == "&gt;" ||
                         entity == "&quot;" || entity == "&apos;";
      const bool numeric = entity.size() > 3 && entity[1] == '#' &&
                           entity.find_first_not_of("0123456789", 2) == entity.size() - 1;
      REQUIRE((named || numeric));
      i = semi + 1;
      continue;
    }
    if (xml[i] != '<') {
      ++i;
      continue;
    }
    const std::size_t end = xml.find('>', i);
    REQUIRE(end != std::string::npos);
    const std::string tag = xml.substr(i + 1, end - i - 1);
    REQUIRE(tag.find('<') == std::string::npos);
    if (tag[0] == '?') {
    } else if (tag[0] == '/') {
      REQUIRE(!stack.empty());
      INFO("closing " << tag << " after " << stack.back());
      REQUIRE(tag.substr(1) == stack.back());
      stack.pop_back();
    } else {
      std::size_t quotes = 0;
      for (char c : tag) quotes += c == '"';
      REQUIRE(quotes % 2 == 0);
      if (tag.back() != '/') stack.push_back(tag.substr(0, tag.find_first_of(" \n")));
    }
    i = end + 1;
  }
  REQUIRE(stack.empty());
}

inline std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

}  // namespace omniplan::test
