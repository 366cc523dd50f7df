// A small typed command-line parser: flags are declared with the variable
// they fill, then parse() walks argv once. "--flag value" and "--flag=value"
// are both accepted; unknown flags and malformed values are usage errors
// (exit code 2) naming the flag.
#pragma once

#include <functional>
#include <glm/vec3.hpp>
#include <optional>
#include <string>
#include <vector>

namespace lamina::cli {

class FlagParser {
 public:
  // `command` as the user types it, e.g. "lamina render"; it prefixes usage and errors.
  explicit FlagParser(std::string command) : command_(std::move(command)) {}

  void flag(const std::string& name, bool* target, const std::string& help);
  void option(const std::string& name, std::string* target, const std::string& help);
  void option(const std::string& name, int* target, const std::string& help);
  void option(const std::string& name, double* target, const std::string& help);
  void option(const std::string& name, glm::dvec3* target, const std::string& help);   // "X,Y,Z"
  void option(const std::string& name, glm::ivec3* target, const std::string& help);   // "X,Y,Z"
  // A flag whose value is parsed by `set`, which throws a usage error itself.
  void option(const std::string& name, std::function<void(const std::string&)> set, const std::string& help);
  // Positional arguments, in order; `required` ones must be present.
  void positional(const std::string& name, std::string* target, bool required, const std::string& help);
  // The remaining positional arguments, after those declared before it (NAME... in the usage).
  void positional_list(const std::string& name, std::vector<std::string>* target, bool required,
                       const std::string& help);

  // Parses args (without the program and command names). --help prints usage and returns false.
  bool parse(const std::vector<std::string>& args);
  // Was this flag given on the command line?
  bool given(const std::string& name) const;
  std::string usage() const;

 private:
  struct Flag {
    std::string name;
    bool takes_value = true;
    std::function<void(const std::string&)> set;
    std::string help;
  };
  struct Positional {
    std::string name;
    std::string* target;
    bool required;
    std::string help;
    std::vector<std::string>* list = nullptr;  // takes every argument left
  };
  std::string command_;
  std::vector<Flag> flags_;
  std::vector<Positional> positionals_;
  std::vector<std::string> given_;
};

double parse_double(const std::string& flag, const std::string& text);
int parse_int(const std::string& flag, const std::string& text);
std::vector<double> parse_list(const std::string& flag, const std::string& text, size_t count);
// One or more comma-separated numbers ("500" or "300,900").
std::vector<double> parse_number_list(const std::string& flag, const std::string& text);

}  // namespace lamina::cli
