#include "lamina/cli/args.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <sstream>

#include "lamina/common/error.h"

namespace lamina::cli {

double parse_double(const std::string& flag, const std::string& text) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(v))
    throw_usage(flag, "expected a finite number, got '" + text + "'");
  return v;
}

int parse_int(const std::string& flag, const std::string& text) {
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || v < -2147483647L || v > 2147483647L)
    throw_usage(flag, "expected an integer, got '" + text + "'");
  return int(v);
}

std::vector<double> parse_list(const std::string& flag, const std::string& text, size_t count) {
  std::vector<double> values;
  std::stringstream stream(text);
  for (std::string item; std::getline(stream, item, ',');) values.push_back(parse_double(flag, item));
  if (values.size() != count)
    throw_usage(flag, "expected " + std::to_string(count) + " comma-separated numbers, got '" + text + "'");
  return values;
}

std::vector<double> parse_number_list(const std::string& flag, const std::string& text) {
  std::vector<double> values;
  std::stringstream stream(text);
  for (std::string item; std::getline(stream, item, ',');) values.push_back(parse_double(flag, item));
  if (values.empty()) throw_usage(flag, "expected one or more comma-separated numbers, got '" + text + "'");
  return values;
}

void FlagParser::flag(const std::string& name, bool* target, const std::string& help) {
  flags_.push_back({name, false, [target](const std::string&) { *target = true; }, help});
}
void FlagParser::option(const std::string& name, std::string* target, const std::string& help) {
  flags_.push_back({name, true, [target](const std::string& v) { *target = v; }, help});
}
void FlagParser::option(const std::string& name, int* target, const std::string& help) {
  flags_.push_back({name, true, [target, name](const std::string& v) { *target = parse_int(name, v); }, help});
}
void FlagParser::option(const std::string& name, double* target, const std::string& help) {
  flags_.push_back({name, true, [target, name](const std::string& v) { *target = parse_double(name, v); }, help});
}
void FlagParser::option(const std::string& name, glm::dvec3* target, const std::string& help) {
  flags_.push_back({name, true,
                    [target, name](const std::string& v) {
                      const auto l = parse_list(name, v, 3);
                      *target = glm::dvec3(l[0], l[1], l[2]);
                    },
                    help});
}
void FlagParser::option(const std::string& name, glm::ivec3* target, const std::string& help) {
  flags_.push_back({name, true,
                    [target, name](const std::string& v) {
                      std::stringstream stream(v);
                      std::vector<int> l;
                      for (std::string item; std::getline(stream, item, ',');) l.push_back(parse_int(name, item));
                      if (l.size() != 3) throw_usage(name, "expected X,Y,Z, got '" + v + "'");
                      *target = glm::ivec3(l[0], l[1], l[2]);
                    },
                    help});
}
void FlagParser::option(const std::string& name, std::function<void(const std::string&)> set,
                        const std::string& help) {
  flags_.push_back({name, true, std::move(set), help});
}
void FlagParser::positional(const std::string& name, std::string* target, bool required, const std::string& help) {
  positionals_.push_back({name, target, required, help});
}

void FlagParser::positional_list(const std::string& name, std::vector<std::string>* target, bool required,
                                 const std::string& help) {
  positionals_.push_back({name + "...", nullptr, required, help, target});
}

bool FlagParser::given(const std::string& name) const {
  return std::find(given_.begin(), given_.end(), name) != given_.end();
}

bool FlagParser::parse(const std::vector<std::string>& args) {
  size_t next_positional = 0;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    if (arg == "--help" || arg == "-h") {
      std::cout << usage();
      return false;
    }
    if (arg.rfind("--", 0) == 0) {
      const size_t eq = arg.find('=');
      const std::string name = arg.substr(2, eq == std::string::npos ? std::string::npos : eq - 2);
      auto it = std::find_if(flags_.begin(), flags_.end(), [&](const Flag& f) { return f.name == name; });
      if (it == flags_.end()) throw_usage("--" + name, "unknown flag for '" + command_ + "' (see --help)");
      std::string value;
      if (it->takes_value) {
        if (eq != std::string::npos) {
          value = arg.substr(eq + 1);
        } else {
          if (i + 1 >= args.size()) throw_usage("--" + name, "needs a value");
          value = args[++i];
        }
      } else if (eq != std::string::npos) {
        throw_usage("--" + name, "takes no value");
      }
      it->set(value);
      given_.push_back(name);
      continue;
    }
    if (next_positional >= positionals_.size())
      throw_usage(arg, "unexpected argument for '" + command_ + "'");
    if (Positional& p = positionals_[next_positional]; p.list)
      p.list->push_back(arg);
    else
      *positionals_[next_positional++].target = arg;
  }
  for (size_t p = next_positional; p < positionals_.size(); ++p)
    if (positionals_[p].required && !(positionals_[p].list && !positionals_[p].list->empty()))
      throw_usage(positionals_[p].name, "missing (see " + command_ + " --help)");
  return true;
}

std::string FlagParser::usage() const {
  std::ostringstream out;
  out << "usage: " << command_;
  for (const auto& p : positionals_) out << (p.required ? " " : " [") << p.name << (p.required ? "" : "]");
  out << " [flags]\n";
  for (const auto& p : positionals_) out << "  " << p.name << "\n      " << p.help << "\n";
  for (const auto& f : flags_) out << "  --" << f.name << (f.takes_value ? " VALUE" : "") << "\n      " << f.help << "\n";
  return out.str();
}

}  // namespace lamina::cli
