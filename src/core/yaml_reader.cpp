#include "core/yaml_reader.hpp"

#include <cmath>
#include <filesystem>

#include "brickkit/errors.hpp"

namespace brickkit {

YamlField::YamlField(YAML::Node node, std::string file, std::string path)
    : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)) {}

YamlField YamlField::LoadFile(const std::string& file) {
  ThrowUnless(std::filesystem::is_regular_file(file), file + ": file not found");
  try {
    return YamlField(YAML::LoadFile(file), file, "");
  } catch (const YAML::Exception& e) {
    throw InputError(file + ":" + std::to_string(e.mark.line + 1) +
                     ": YAML syntax error: " + e.msg);
  }
}

std::string YamlField::Where() const {
  std::string w = file_ + ":" + std::to_string(line());
  if (!path_.empty()) w += ": field '" + path_ + "'";
  return w;
}

void YamlField::Fail(const std::string& problem) const {
  throw InputError(Where() + ": " + problem);
}

void YamlField::ExpectMap(std::initializer_list<const char*> known) const {
  if (!node_.IsMap()) Fail("expected a mapping of fields");
  for (const auto& kv : node_) {
    const std::string key = kv.first.as<std::string>();
    bool ok = false;
    for (const char* k : known) ok = ok || key == k;
    if (!ok) {
      std::string list;
      for (const char* k : known) list += (list.empty() ? "" : ", ") + std::string(k);
      throw InputError(file_ + ":" + std::to_string(kv.first.Mark().line + 1) +
                       ": unknown field '" + (path_.empty() ? "" : path_ + ".") + key +
                       "' (known: " + list + ")");
    }
  }
}

YamlField YamlField::operator[](const std::string& key) const {
  const std::string child = path_.empty() ? key : path_ + "." + key;
  if (!node_.IsMap()) return YamlField(YAML::Node(), file_, child);
  YAML::Node n = node_[key];
  // An undefined child keeps the parent's mark so that "missing" errors point near it.
  return YamlField(n.IsDefined() ? n : YAML::Node(), file_, child);
}

std::vector<YamlField> YamlField::Items() const {
  if (!node_.IsSequence()) Fail("expected a list");
  std::vector<YamlField> items;
  for (size_t i = 0; i < node_.size(); ++i)
    items.emplace_back(node_[i], file_, path_ + "[" + std::to_string(i) + "]");
  return items;
}

double YamlField::AsDouble() const {
  if (!node_.IsScalar()) Fail("expected a number");
  double v = 0;
  try {
    v = node_.as<double>();
  } catch (const YAML::Exception&) {
    Fail("'" + node_.Scalar() + "' is not a number");
  }
  if (!std::isfinite(v)) Fail("must be finite");
  return v;
}

int YamlField::AsInt() const {
  const double v = AsDouble();
  if (v != std::floor(v) || std::abs(v) > 1e9) Fail("expected a whole number");
  return static_cast<int>(v);
}

bool YamlField::AsBool() const {
  try {
    return node_.as<bool>();
  } catch (const YAML::Exception&) {
    Fail("expected true or false");
  }
}

std::string YamlField::AsString() const {
  if (!node_.IsScalar()) Fail("expected a string");
  return node_.Scalar();
}

std::vector<double> YamlField::AsDoubles(size_t n) const {
  if (!node_.IsSequence() || node_.size() != n)
    Fail("expected a list of " + std::to_string(n) + " numbers");
  std::vector<double> out;
  for (const YamlField& item : Items()) out.push_back(item.AsDouble());
  return out;
}

double YamlField::Get(const std::string& key, double fallback) const {
  const YamlField f = (*this)[key];
  return f.defined() ? f.AsDouble() : fallback;
}
int YamlField::GetInt(const std::string& key, int fallback) const {
  const YamlField f = (*this)[key];
  return f.defined() ? f.AsInt() : fallback;
}
bool YamlField::GetBool(const std::string& key, bool fallback) const {
  const YamlField f = (*this)[key];
  return f.defined() ? f.AsBool() : fallback;
}
std::string YamlField::GetString(const std::string& key, const std::string& fallback) const {
  const YamlField f = (*this)[key];
  return f.defined() ? f.AsString() : fallback;
}

YamlField YamlField::RequireField(const std::string& key) const {
  const YamlField f = (*this)[key];
  if (!f.defined()) Fail("missing required field '" + key + "'");
  return f;
}
double YamlField::Require(const std::string& key) const { return RequireField(key).AsDouble(); }

std::array<double, 2> YamlField::AsRange() const {
  if (node_.IsScalar()) {
    const double v = AsDouble();
    return {v, v};
  }
  const std::vector<double> v = AsDoubles(2);
  if (v[0] > v[1]) Fail("range [lo, hi] has lo > hi");
  return {v[0], v[1]};
}

std::array<double, 2> YamlField::GetRange(const std::string& key,
                                          std::array<double, 2> fallback) const {
  const YamlField f = (*this)[key];
  return f.defined() ? f.AsRange() : fallback;
}

}  // namespace brickkit
