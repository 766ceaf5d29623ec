#pragma once
// Shared plumbing of the medskel command-line tools: argument parsing with the same option
// names everywhere, one-line errors, per-stage timing.
#include <chrono>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace medskel {
namespace tools {

struct OptionSpec {
  std::string name;  ///< without the leading "--"
  std::string meta;  ///< value placeholder, empty for a flag
  std::string help;
  std::string default_value;
};

class Arguments {
 public:
  Arguments(std::string tool, std::string synopsis, std::string description,
            std::vector<std::string> positional_names, std::vector<OptionSpec> options);

  /** Parses argv. Returns false after printing help (-h/--help) or the version (--version);
   *  with --print-config (where a tool has it) the positional arguments may be left out. Throws
   *  UsageError on an unknown option, a missing value or a wrong number of positionals. */
  bool parse(int argc, char** argv);
  std::size_t positionalCount() const { return positional_.size(); }

  const std::string& positional(std::size_t i) const { return positional_[i]; }
  bool has(const std::string& name) const { return values_.count(name) > 0; }
  bool flag(const std::string& name) const { return has(name); }
  std::string get(const std::string& name) const;
  /** Every value given for a repeatable option, in order. */
  std::vector<std::string> getAll(const std::string& name) const;
  double getDouble(const std::string& name) const;
  int getInt(const std::string& name) const;
  void printHelp() const;

 private:
  const OptionSpec* find(const std::string& name) const;
  std::string tool_, synopsis_, description_;
  std::vector<std::string> positional_names_;
  std::vector<OptionSpec> options_;
  std::vector<std::string> positional_;
  std::map<std::string, std::string> values_;
  std::multimap<std::string, std::string> all_values_;
};

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/** Runs `body`, turning medskel::Error / UsageError / std::exception into one line on stderr
 *  ("<tool>: error: ...") and exit status 1 (2 for usage errors). */
int runTool(const std::string& tool, const std::function<int()>& body);

/** Wall-clock timer for the per-stage lines the tools print. */
class StageTimer {
 public:
  StageTimer() : start_(std::chrono::steady_clock::now()) {}
  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::chrono::steady_clock::time_point start_;
};

/** Prints "  <stage>: <seconds> s  (<detail>)" to stdout. */
void reportStage(const std::string& stage, double seconds, const std::string& detail = "");

}  // namespace tools
}  // namespace medskel
