// A kit order: how many bricks of each colour. Validated whole before any motion.
#pragma once

#include <iosfwd>
#include <map>
#include <string>
#include <vector>

namespace brickkit {

using Order = std::map<std::string, int>;  // colour -> count

// Reads {"red": 2, "blue": 3} (JSON) or red: 2 / blue: 3 (YAML), optionally under a top-level
// "order" key. Throws InputError naming the file and the bad value.
Order LoadOrderFile(const std::string& path);

// Parses a count given on the command line ("--red", "3"); InputError names the flag.
int ParseCount(const std::string& flag, const std::string& text);

// Adds "COLOUR=N" (from --want) to the order; InputError on a malformed item.
void AddWant(const std::string& item, Order* order);

// Throws InputError unless every colour is known, every count is a whole number >= 0, the
// total is at least 1 and at most `capacity`. `source` names where the order came from.
void ValidateOrder(const Order& order, const std::vector<std::string>& known_colours, int capacity,
                   const std::string& source);

// The course project's prompt: asks for each known colour in turn on `out`, reads from `in`.
Order PromptOrder(std::istream& in, std::ostream& out, const std::vector<std::string>& colours);

// "red 2, blue 3"
std::string Describe(const Order& order);

}  // namespace brickkit
