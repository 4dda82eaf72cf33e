#include "brickkit/order.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "brickkit/errors.hpp"
#include "core/yaml_reader.hpp"

namespace brickkit {

int ParseCount(const std::string& flag, const std::string& text) {
  size_t used = 0;
  long value = -1;
  try {
    value = std::stol(text, &used);
  } catch (...) {
    used = 0;
  }
  ThrowUnless(used == text.size() && !text.empty(),
              flag + ": '" + text + "' is not a whole number");
  ThrowUnless(value >= 0, flag + ": " + text + " is negative; counts are whole numbers >= 0");
  ThrowUnless(value <= 1000, flag + ": " + text + " is too large");
  return static_cast<int>(value);
}

void AddWant(const std::string& item, Order* order) {
  const size_t eq = item.find('=');
  ThrowUnless(eq != std::string::npos && eq > 0, "--want: expected COLOUR=N, got '" + item + "'");
  const std::string colour = item.substr(0, eq);
  (*order)[colour] += ParseCount("--want " + colour, item.substr(eq + 1));
}

Order LoadOrderFile(const std::string& path) {
  ThrowUnless(std::filesystem::is_regular_file(path), path + ": order file not found");
  // YAML is a superset of JSON: one reader for both, with line numbers.
  YamlField root = YamlField::LoadFile(path);
  if (root.node().IsMap() && root["order"].defined()) root = root["order"];
  if (!root.node().IsMap()) root.Fail("an order is a mapping of colour to count");
  Order order;
  for (const auto& kv : root.node()) {
    const std::string colour = kv.first.as<std::string>();
    const YamlField count(kv.second, path, colour);
    const double v = count.AsDouble();
    if (v < 0 || v != std::floor(v)) count.Fail("must be a whole number >= 0");
    order[colour] = static_cast<int>(v);
  }
  return order;
}

void ValidateOrder(const Order& order, const std::vector<std::string>& known, int capacity,
                   const std::string& source) {
  int total = 0;
  for (const auto& [colour, n] : order) {
    if (std::find(known.begin(), known.end(), colour) == known.end()) {
      std::string list;
      for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
      throw InputError(source + ": unknown colour '" + colour + "' (this cell knows: " + list +
                       ")");
    }
    ThrowUnless(n >= 0, source + ": count for " + colour + " is negative");
    total += n;
  }
  ThrowUnless(total >= 1, source + ": the order is empty (ask for at least one brick)");
  ThrowUnless(total <= capacity, source + ": " + std::to_string(total) +
                                     " bricks exceed the bin's capacity of " +
                                     std::to_string(capacity));
}

Order PromptOrder(std::istream& in, std::ostream& out, const std::vector<std::string>& colours) {
  Order order;
  for (const std::string& c : colours) {
    out << "How many " << c << " bricks? " << std::flush;
    std::string line;
    if (!std::getline(in, line)) throw InputError("prompt: no answer for " + c);
    line.erase(0, line.find_first_not_of(" \t"));
    line.erase(line.find_last_not_of(" \t\r") + 1);
    order[c] = ParseCount("prompt (" + c + ")", line.empty() ? "0" : line);
  }
  return order;
}

std::string Describe(const Order& order) {
  std::string s;
  for (const auto& [colour, n] : order)
    s += (s.empty() ? "" : ", ") + colour + " " + std::to_string(n);
  return s.empty() ? "nothing" : s;
}

}  // namespace brickkit
