/// Typed errors of mpm_module. A host (the LIGGGHTS fixes) turns them into its own error messages.
#pragma once

#include <stdexcept>
#include <cstdio>
#include <string>

namespace mpm {

/// A parameter outside its allowed range. what() names the parameter, the value and the range.
class ParameterError : public std::invalid_argument {
 public:
  ParameterError(const std::string &parameter, double value, const std::string &allowed)
      : std::invalid_argument(parameter + " = " + fmt(value) + " is outside its allowed range " + allowed),
        parameter_(parameter), value_(value), allowed_(allowed) {}
  const std::string &parameter() const { return parameter_; }
  double value() const { return value_; }
  const std::string &allowed() const { return allowed_; }

 private:
  static std::string fmt(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
  }
  std::string parameter_;
  double value_;
  std::string allowed_;
};

/// A time step above the continuum's stable limit.
class TimeStepError : public std::runtime_error {
 public:
  TimeStepError(double dt, double dt_max, const std::string &detail)
      : std::runtime_error(detail), dt_(dt), dt_max_(dt_max) {}
  double dt() const { return dt_; }
  double dt_max() const { return dt_max_; }

 private:
  double dt_, dt_max_;
};

/// A grid or decomposition that cannot hold the material (a point outside the grid's reach).
class DomainError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace mpm
