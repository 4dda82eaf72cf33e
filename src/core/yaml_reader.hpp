// Reading configuration from YAML with errors that name the file, the line and the field.
// Every mapping is checked against the fields its reader knows, so a misspelt field is an
// error rather than a silently ignored default.
#pragma once

#include <yaml-cpp/yaml.h>

#include <array>
#include <initializer_list>
#include <string>
#include <vector>

namespace brickkit {

// A node together with the file it came from and its dotted field path ("camera.fovy").
class YamlField {
 public:
  YamlField(YAML::Node node, std::string file, std::string path);

  // Parses a whole file; a syntax error is an InputError "file:line: message".
  static YamlField LoadFile(const std::string& file);

  bool defined() const { return node_.IsDefined() && !node_.IsNull(); }
  int line() const { return node_.Mark().line + 1; }
  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }
  const YAML::Node& node() const { return node_; }

  // "file:line: field 'path'" for messages.
  std::string Where() const;
  [[noreturn]] void Fail(const std::string& problem) const;

  // Throws unless this is a mapping whose keys are all in `known`.
  void ExpectMap(std::initializer_list<const char*> known) const;
  YamlField operator[](const std::string& key) const;  // child of a mapping (may be undefined)
  std::vector<YamlField> Items() const;                // elements of a sequence (throws if not)

  double AsDouble() const;
  int AsInt() const;
  bool AsBool() const;
  std::string AsString() const;
  std::vector<double> AsDoubles(size_t n) const;  // a sequence of exactly n numbers

  // Optional fields with a default.
  double Get(const std::string& key, double fallback) const;
  int GetInt(const std::string& key, int fallback) const;
  bool GetBool(const std::string& key, bool fallback) const;
  std::string GetString(const std::string& key, const std::string& fallback) const;

  // Required fields.
  double Require(const std::string& key) const;
  YamlField RequireField(const std::string& key) const;

  // A range [lo, hi]: either one number (lo = hi) or a pair with lo <= hi.
  std::array<double, 2> AsRange() const;
  std::array<double, 2> GetRange(const std::string& key, std::array<double, 2> fallback) const;

 private:
  YAML::Node node_;
  std::string file_, path_;
};

}  // namespace brickkit
